#pragma once
// brickyard run --plot: plot/all.py run by Debian's /usr/bin/python3 on a results directory.
#include <string>

namespace brickyard {

// plot/all.py of the source tree this binary was built from, else <binary's folder>/../share/brickyard/plot/all.py.
// Throws InputError naming both places, and /usr/bin/python3 when that is missing, before any work is done.
std::string find_plot_script();

// Runs the script on RESULTS_DIR into OUT_DIR; returns 0, or the script's exit code with its one-line error already
// on stderr (2 for a missing or malformed file, 77 when matplotlib is not importable).
int run_plot_script(const std::string& script, const std::string& results_dir, const std::string& out_dir);

}  // namespace brickyard
