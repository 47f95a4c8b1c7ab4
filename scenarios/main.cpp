// vgdr command line: see `vgdr --help`.
#include <CLI/CLI.hpp>
int main(int argc, char** argv) {
  CLI::App app{"vgdr - the virtual gravitational displacement rheometer"};
  CLI11_PARSE(app, argc, argv);
  return 0;
}
