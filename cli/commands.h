// Subcommands of the `creatureshop` CLI (shared/contracts/cli.md). Each returns the exit status
// and never lets an exception escape.
#pragma once

namespace cs::cli {

int run_build(int argc, char** argv);    // creatureshop build ...
int run_capture(int argc, char** argv);  // creatureshop capture ...
int run_suggest(int argc, char** argv);  // creatureshop suggest ...

}  // namespace cs::cli
