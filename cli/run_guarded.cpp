#include <iostream>

#include "commands.h"
#include "error.h"

namespace edgep4::cli {

void set_example(CLI::App* cmd, const std::string& example) { cmd->footer("\nExample:\n  " + example + "\n"); }

int run_guarded(const Runner& run) {
  if (!run) return 2;
  try {
    const int code = run();
    // Reports on stdout are outputs too: to a full disk or a closed pipe, they failed.
    std::cout.flush();
    if (!std::cout) throw RuntimeError("cannot write to standard output");
    return code;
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
