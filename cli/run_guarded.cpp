#include <iostream>

#include "commands.h"
#include "error.h"

namespace edgep4::cli {

void set_example(CLI::App* cmd, const std::string& example) { cmd->footer("\nExample:\n  " + example + "\n"); }

int run_guarded(const Runner& run) {
  if (!run) return 2;
  try {
    return run();
  } catch (const InputError& e) {
    std::cerr << "edgep4: " << e.what() << "\n";
    return 2;
  } catch (const RuntimeError& e) {
    std::cerr << "edgep4: " << e.what() << "\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "edgep4: internal error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace edgep4::cli
