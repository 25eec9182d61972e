#pragma once
// The brickyard subcommands. Each takes its own arguments (argv[0] is the subcommand name), prints JSON on stdout
// only with --json, everything else on stderr, and returns the exit code. Bad input throws brickyard::InputError.
#include <stdexcept>
#include <string>

namespace brickyard {

// Bad input: the message is the whole line to print ("FILE: /json/pointer: expected …, got …"); exit code 2.
class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

int cmd_distribute(int argc, char** argv);
int cmd_schedule(int argc, char** argv);
int cmd_camera_path(int argc, char** argv);
int cmd_run(int argc, char** argv);
int cmd_trace(int argc, char** argv);         // gpu: measure per-job costs along the camera path
int cmd_render_frame(int argc, char** argv);  // gpu (or CPU reference): one composited PNG
int cmd_calibrate(int argc, char** argv);     // fit the cost model to a trace
int cmd_trace_stats(int argc, char** argv);   // the regime a trace puts the paper's mechanisms in
int cmd_trace_encode(int argc, char** argv);  // a trace rewritten with another cost encoding, and the loss
int cmd_render(int argc, char** argv);        // the real distributed render under mpirun, with its prediction
int cmd_step_error(int argc, char** argv);    // the ray step against image error and render time (CPU reference)

}  // namespace brickyard
