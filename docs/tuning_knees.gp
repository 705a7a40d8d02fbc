# The seed-units knee (--objectives g1,g2) beside the default normalised knee
# and manual set 4, flown on the seed case (README, "Seed units against
# normalised goals"). Regenerate (from the repository root):
#   sera tune --config examples/configs/seed_case.yaml --objectives g1,g2 --out runs/seed-units
#   sera tune --out runs/normalised
#   sera simulate --run runs/seed-units --row knee --out runs/seed-units/knee
#   sera simulate --run runs/normalised --row knee --out runs/normalised/knee
#   sera simulate --gains set4 --out runs/set4
#   gnuplot -e "seed='runs/seed-units/knee/trajectory.csv'; norm='runs/normalised/knee/trajectory.csv'; \
#               set4='runs/set4/trajectory.csv'; out='docs/tuning_knees.png'" docs/tuning_knees.gp
set terminal pngcairo size 760,520 font ',9'
set output out
set datafile separator ','
set key autotitle columnhead
set multiplot layout 2,1
set grid
set xrange [0:32]
set logscale y
set yrange [1e-5:5]  # the normalised knee settles below a millimetre
set format y '10^{%L}'
set ylabel 'position error |p_{ref} - p| (m)'
set xlabel 't (s)'
set key top right
perr(c) = sqrt((column('x_ref') - column('x'))**2 + (column('y_ref') - column('y'))**2 + (column('z_ref') - column('z'))**2)
plot seed using 't':(perr(0)) with lines lw 2 lc rgb '#d62728' title 'seed-units knee (g1,g2)', \
     norm using 't':(perr(0)) with lines lw 2 lc rgb '#1f77b4' title 'normalised knee (default goals)', \
     set4 using 't':(perr(0)) with lines lw 1 dt 2 lc rgb 'black' title 'manual set 4', \
     0.1 with lines dt 3 lc rgb 'gray40' title '0.1 m band'
unset logscale y
set format y '%g'
set yrange [-1:3.2]
set ylabel 'z (m)'
plot seed using 't':'z' with lines lw 2 lc rgb '#d62728' title 'seed-units knee (g1,g2)', \
     norm using 't':'z' with lines lw 2 lc rgb '#1f77b4' title 'normalised knee (default goals)', \
     set4 using 't':'z' with lines lw 1 dt 2 lc rgb 'black' title 'manual set 4', \
     1.0 with lines dt 3 lc rgb 'gray40' title 'reference'
unset multiplot
