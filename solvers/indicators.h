#pragma once
// Quality indicators of an approximation of a Pareto front (hypervolume, IGD,
// spread) and knee-point selection. Point sets are matrices with one point
// per column (m objectives x N points), all objectives minimised. Every
// function throws std::invalid_argument on a NaN, an empty set where a point
// is needed, or mismatched dimensions.

#include <vector>

#include <Eigen/Core>

namespace sera::solvers {

/// Hypervolume: the Lebesgue measure of the region dominated by the points
/// and bounded above by the reference point r (dim m) (Zitzler & Thiele
/// 1998). Only points with f_i < r_i in every objective contribute; +inf
/// objectives are allowed (they contribute nothing). Exact for every m:
///   m = 1: r - min f;
///   m = 2: a sweep over f1, O(N log N);
///   m = 3: a sweep over f3 keeping the (f1, f2) staircase in a sorted map
///          (Beume, Fonseca, Lopez-Ibanez, Paquete & Vahrenhold 2009), O(N log N);
///   m >= 4: WFG (While, Bradstreet & Barone 2012), with the 2-D sweep at the
///          bottom of its recursion.
///
///   Eigen::MatrixXd front(2, 3);
///   front << 1, 2, 3,
///            3, 2, 1;
///   double hv = Hypervolume(front, Eigen::Vector2d(4, 4));  // 6
double Hypervolume(const Eigen::MatrixXd& points, const Eigen::VectorXd& reference);

/// WFG on its own, for any m >= 2 (Hypervolume() uses it for m >= 4); kept
/// public so that tests can check it against the sweeps in 2-D and 3-D.
double HypervolumeWfg(const Eigen::MatrixXd& points, const Eigen::VectorXd& reference);

/// Inverted generational distance (Coello Coello & Reyes Sierra 2004): the
/// mean, over the points of the reference front (a sample of the true front),
/// of the Euclidean distance to the nearest point of the approximation.
/// Smaller is better; 0 when every reference point is in the approximation.
double InvertedGenerationalDistance(const Eigen::MatrixXd& approximation,
                                    const Eigen::MatrixXd& reference_front);

/// Spread (diversity) of an approximation against a reference front. For
/// m = 2, Deb et al. 2002's Delta: with the approximation sorted by f1, d_i the
/// N - 1 distances between neighbours and mean d, and d_f, d_l the distances
/// from the reference front's two extreme points (min f1, min f2) to the
/// approximation's boundary points,
///   Delta = (d_f + d_l + sum_i |d_i - mean d|) / (d_f + d_l + (N - 1) mean d).
/// For m >= 3 the generalised spread of Zhou, Jin, Zhang, Sendhoff & Tsang
/// 2006: d_i is each point's distance to its nearest neighbour in the
/// approximation, and the extremes e_j (the reference point with minimal f_j)
/// contribute their distance to the approximation:
///   Delta = (sum_j d(e_j) + sum_i |d_i - mean d|) / (sum_j d(e_j) + N mean d).
/// 0 for a perfectly even set that reaches the extremes; larger is worse.
/// Needs at least 2 points in the approximation.
double Spread(const Eigen::MatrixXd& approximation, const Eigen::MatrixXd& reference_front);

/// Indices of the points of a set that no other point of the set dominates
/// (identical points are all kept), ascending.
std::vector<int> NonDominatedIndices(const Eigen::MatrixXd& points);

/// Knee point of a front: the point farthest, towards the ideal point, from
/// the hyperplane through the front's extreme points after normalising each
/// objective to [0, 1] over the front (Das 1999's normal-boundary-intersection
/// view of the knee; the same measure as the distance to the extreme line in
/// Deb & Gupta 2011 for two objectives and the extreme hyperplane of Zhang,
/// Tian & Jin 2015's KnEA for more). The extreme point of objective j is the
/// front's corner on that axis, the minimiser of the achievement scalarising
/// function max_k f_k / w_k with w_j = 1 and 1e-6 elsewhere (Deb & Jain
/// 2014); for two objectives the line runs through the points of minimal f2
/// and minimal f1, and the knee is the point that gives up the least in one
/// objective for the most in the other. If the
/// extreme points do not span a hyperplane (degenerate front) the plane
/// sum_i f_i = 1 of the normalised objectives is used. Ties go to the lowest
/// index. The set should be non-dominated (pass a front); returns a column
/// index into front.
int KneePointIndex(const Eigen::MatrixXd& front);

}  // namespace sera::solvers
