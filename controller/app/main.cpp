// hil-controller: the vehicle binary. Everything is in the hil_controller_node library
// (controller/app/include/hil/controller_node/): the DroneCAN node (node.hpp), the conversions
// (convert.hpp), the event loop (run.hpp), the command line (cli.hpp) and the report (report.hpp).
#include "hil/controller_node/run.hpp"

int main(int argc, char** argv) {
  return hil::controller_node::controller_main(argc, argv);
}
