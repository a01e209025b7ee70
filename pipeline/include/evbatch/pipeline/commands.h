#pragma once
// The evbatch command line. main() only forwards here.

namespace evbatch::pipeline {

// Returns the process exit status: 0 success, 2 bad usage or config, 3 nothing could run,
// 1 other errors.
int run_command_line(int argc, char** argv);

}  // namespace evbatch::pipeline
