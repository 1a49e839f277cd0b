// safehands: the project's command (see `safehands --help` and tools/cli.cpp).
#include "tools/commands.hpp"

int main(int argc, char** argv) { return safehands::tools::run_cli(argc, argv); }
