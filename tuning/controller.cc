#include "sera/tuning/controller.h"

namespace sera::tuning {

ControlCommand ZeroInputController::Update(const ControllerInput& input) {
  ControlCommand command;
  command.w = Eigen::VectorXd::Zero(4 + num_links_);
  command.attitude_reference = {0.0, 0.0, input.reference.yaw};
  return command;
}

}  // namespace sera::tuning
