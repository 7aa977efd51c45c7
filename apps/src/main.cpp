#include "starfix/apps/io_util.hpp"
#include "starfix/apps/run_cli.hpp"

int main(int argc, char** argv) {
  starfix::apps::keep_freed_memory();
  return starfix::apps::run_cli(argc, argv);
}
