#include "sera/models/rotor_mixing.h"

#include <Eigen/LU>

namespace sera::models {

RotorMixing::RotorMixing(double l, double c) {
  xi_ << 1, 1, 1, 1,  //
      0, l, 0, -l,    //
      -l, 0, l, 0,    //
      c, -c, c, -c;
  xi_inverse_ = xi_.inverse();
}

Eigen::Vector4d RotorMixing::Clip(const Eigen::Vector4d& f, double f_min, double f_max) {
  return f.cwiseMax(f_min).cwiseMin(f_max);
}

}  // namespace sera::models
