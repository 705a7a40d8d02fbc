% Cross-check of a sampled SISO loop exported by sera (toolbox/io/state_space_text.h)
% with Octave's control package: its own frequency response (freqresp), root
% finding (fzero) and eig. Arguments are data: the loop file, then the
% brackets [w_lo w_hi] of a gain crossover and [p_lo p_hi] of a phase
% crossover (rad/s). Prints: w_c, phase margin (deg), w_p, gain margin (dB),
% the closed loop's spectral radius.
args = argv();
M = dlmread(args{1});
T = M(1, 1);
n = M(1, 2);
A = M(2:n + 1, 1:n);
B = M(n + 2, 1:n)';
C = M(n + 3, 1:n);
D = M(n + 4, 1);
pkg load control
sys = ss(A, B, C, D, T);
L = @(w) squeeze(freqresp(sys, w));
opts = optimset('TolX', 1e-14);
wc = fzero(@(w) abs(L(w)) - 1, [str2double(args{2}) str2double(args{3})], opts);
pm = mod(angle(L(wc)) * 180 / pi, 360) - 180;  % 180 + arg L in [-180, 180)
wp = fzero(@(w) imag(L(w)), [str2double(args{4}) str2double(args{5})], opts);
gm = -20 * log10(abs(L(wp)));
% Closing the loop (negative feedback, u = -y) gives A - B C.
rho = max(abs(eig(A - B * C)));
printf('%.17g %.17g %.17g %.17g %.17g\n', wc, pm, wp, gm, rho);
