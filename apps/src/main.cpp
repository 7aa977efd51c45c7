#include "starfix/apps/commands.hpp"

int main(int argc, char** argv) {
  return starfix::apps::run_cli(argc, argv);
}
