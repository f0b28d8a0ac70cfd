// Builds without DYNKERN_MPI: one process, always.
#include <cstdlib>

#include "dynkern/distributed/communicator.hpp"

namespace dynkern::distributed {

bool available() { return false; }

const Communicator& world() { return self(); }

Session::Session(int*, char***) {}
Session::~Session() = default;

void abort_all(int code) { std::exit(code); }

}  // namespace dynkern::distributed
