#include "sera/models/aerial_manipulator.h"

#include "sera/models/aerial_manipulator-inl.h"

namespace sera::models {

template class AerialManipulator<double>;
template Matrix3<double> EulerZyxRotation<double>(const double&, const double&, const double&);
template Matrix3<double> EulerRateToBodyRate<double>(const double&, const double&);

}  // namespace sera::models
