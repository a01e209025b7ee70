#include "evbatch/pipeline/commands.h"

int main(int argc, char** argv) { return evbatch::pipeline::run_command_line(argc, argv); }
