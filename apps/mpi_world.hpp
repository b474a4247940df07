// The MPI world of `dhosmc sweep` and `dhosmc tune` (built with DHOSMC_WITH_MPI): MPI starts only
// under a launcher; otherwise (or without MPI) the world is one rank and the calls below that
// talk to other ranks are never reached. Only the main thread calls them (MPI_THREAD_FUNNELED).
#pragma once

#include <functional>
#include <string>

namespace dhosmc::cli {

struct World {
  int rank = 0, size = 1, local_size = 1;  ///< local_size: the ranks on this machine
  bool mpi = false;
};

/// Starts MPI when the process runs under mpirun/srun (its environment says so), else size 1.
World init_world();

/// Runs `body` and ends MPI. Every rank validates the same input, so an InputError is thrown on
/// rank 0 alone (to be reported) while the other ranks return 2; any other exception aborts the
/// job from a peer and is rethrown on rank 0. MPI ends in a sleeping wait for the slowest rank.
int run_in_world(const World& world, const std::function<int()>& body);

/// Rank 0's `bytes` on every rank. With `sleeping`, the wait sleeps between tests (a blocking MPI
/// call spins a core the busy ranks need): for ranks that wait for rank 0's next command.
void broadcast(const World& world, std::string& bytes, bool sleeping = false);
void broadcast(const World& world, int& value);

/// Sends `bytes` to rank 0 under `tag` (> 0).
void send_to_root(const World& world, int tag, const std::string& bytes);

struct Message {
  int source = 0, tag = 0;
  std::string bytes;
};
/// Receives a message that has arrived (from any rank, any tag) if there is one; never waits.
bool poll_message(const World& world, Message& message);

}  // namespace dhosmc::cli
