#include "sera/tuning/controller.h"

#include <stdexcept>

namespace sera::tuning {

void Controller::BeginUpdate(const ControllerInput&, double*, ControlCommand*) {
  throw std::logic_error("controller " + Name() + ": its update is not split at the inverse dynamics");
}

void Controller::FinishUpdate(const double*, const models::FixedLinkDynamics::EulerSinCos&, ControlCommand*) {
  throw std::logic_error("controller " + Name() + ": its update is not split at the inverse dynamics");
}

ControlCommand ZeroInputController::Update(const ControllerInput& input) {
  ControlCommand command;
  command.w = Eigen::VectorXd::Zero(4 + num_links_);
  command.attitude_reference = {0.0, 0.0, input.reference.yaw};
  return command;
}

}  // namespace sera::tuning
