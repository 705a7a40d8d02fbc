#include "sera/models/changing_environment.h"

namespace sera::models {

int IdentifyChange(const ChangingEnvironment& env, const std::vector<int>& before,
                   const std::vector<int>& after) {
  if (before == after) return 0;
  std::unique_ptr<ChangingEnvironment> copy = env.CloneChanging();
  for (int m = 1; m <= env.num_changes(); ++m) {
    copy->SetEnvironmentState(before);
    copy->ApplyChange(m);
    if (copy->environment_state() == after) return m;
  }
  return -1;
}

}  // namespace sera::models
