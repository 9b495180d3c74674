// A deploy step's failure message says how the tool ended.
#include <gtest/gtest.h>

#include "deploy.h"

namespace edgep4 {
namespace {

using namespace std::chrono_literals;

std::string failure_of(ProcessRequest request) {
  SystemProcessRunner runner;
  try {
    run_step(runner, "build", std::move(request));
  } catch (const StepFailure& e) {
    return e.what();
  }
  return "no failure";
}

TEST(RunStep, ATimeoutSaysTheToolWasKilledAndByWhichSignal) {
  ProcessRequest request;
  request.argv = {"/bin/sleep", "30"};
  request.timeout = 200ms;
  const std::string message = failure_of(request);
  EXPECT_EQ(message.substr(0, message.find('\n')),
            "step 'build' failed: sleep did not finish within 200 ms: killed by signal 15 (SIGTERM) after the timeout");
}

TEST(RunStep, AnExitCodeIsReportedAsSuch) {
  ProcessRequest request;
  request.argv = {"/bin/sh", "-c", "echo broken >&2; exit 3"};
  EXPECT_EQ(failure_of(request), "step 'build' failed: sh exited with code 3\n  command: /bin/sh -c 'echo broken >&2; exit 3'\n"
                                 "  stderr:\n    broken");
}

}  // namespace
}  // namespace edgep4
