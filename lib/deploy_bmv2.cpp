// BMv2: p4c-bm2-ss → simple_switch (started or attached) → simple_switch_CLI, read back.
#include "deploy_targets.h"

namespace edgep4 {

void check_bmv2_inputs(const DeployOptions& options) {
  check_rendered_dir(options.rendered_dir, DeployTarget::bmv2);
  throw InputError("--target bmv2: BMv2 deploy is not implemented yet in this version");
}

DeployResult deploy_bmv2(const DeployOptions& options, ProcessRunner&, std::ostream&) {
  check_bmv2_inputs(options);
  return {};
}

}  // namespace edgep4
