#include "mpi_world.hpp"

#include <chrono>
#include <cstdlib>
#include <stdexcept>
#include <thread>

#include "dhosmc/error.hpp"

#ifdef DHOSMC_WITH_MPI
#include <mpi.h>
#endif

namespace dhosmc::cli {
namespace {

#ifdef DHOSMC_WITH_MPI
// Waits for `req`, sleeping 1 ms between tests when `sleeping`.
void wait(MPI_Request& req, bool sleeping) {
  if (!sleeping) {
    MPI_Wait(&req, MPI_STATUS_IGNORE);
    return;
  }
  for (int done = 0; !done;) {
    MPI_Test(&req, &done, MPI_STATUS_IGNORE);
    if (!done) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
}

// MPI_Finalize busy-waits for the slowest rank, taking a core from its workers: wait in a
// sleeping loop on a non-blocking barrier first.
void finalize_quietly() {
  MPI_Request req;
  MPI_Ibarrier(MPI_COMM_WORLD, &req);
  wait(req, true);
  MPI_Finalize();
}
#endif

[[noreturn]] void no_mpi() {
  throw std::logic_error("dhosmc: an MPI call in a world of one rank");
}

}  // namespace

World init_world() {
  World w;
#ifdef DHOSMC_WITH_MPI
  // Only under a launcher: a plain run never starts MPI.
  if (std::getenv("OMPI_COMM_WORLD_SIZE") || std::getenv("PMI_SIZE") || std::getenv("PMIX_RANK")) {
    int provided = 0;
    MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
    MPI_Comm_rank(MPI_COMM_WORLD, &w.rank);
    MPI_Comm_size(MPI_COMM_WORLD, &w.size);
    MPI_Comm local;
    MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, w.rank, MPI_INFO_NULL, &local);
    MPI_Comm_size(local, &w.local_size);
    MPI_Comm_free(&local);
    w.mpi = true;
  }
#endif
  return w;
}

int run_in_world(const World& world, const std::function<int()>& body) {
  int code = 0;
  try {
    code = body();
  } catch (const InputError&) {
#ifdef DHOSMC_WITH_MPI
    if (world.mpi) finalize_quietly();
    if (world.mpi && world.rank != 0) return 2;
#endif
    throw;
  } catch (...) {
#ifdef DHOSMC_WITH_MPI
    if (world.mpi && world.rank != 0) MPI_Abort(MPI_COMM_WORLD, 1);
    // The peers end in finalize_quietly's barrier: join it (after a plain MPI_Finalize here
    // they would wait in it until mpirun kills them).
    if (world.mpi) finalize_quietly();
#endif
    throw;
  }
#ifdef DHOSMC_WITH_MPI
  if (world.mpi) finalize_quietly();
#endif
  (void)world;
  return code;
}

void broadcast(const World& world, std::string& bytes, bool sleeping) {
  if (!world.mpi) return;
#ifdef DHOSMC_WITH_MPI
  // Non-blocking on every rank (a blocking and a non-blocking collective do not match).
  long long size = static_cast<long long>(bytes.size());
  MPI_Request req;
  MPI_Ibcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD, &req);
  wait(req, sleeping);
  bytes.resize(static_cast<std::size_t>(size));
  if (size == 0) return;
  MPI_Ibcast(bytes.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD, &req);
  wait(req, sleeping);
#else
  (void)bytes, (void)sleeping;
  no_mpi();
#endif
}

void broadcast(const World& world, int& value) {
  if (!world.mpi) return;
#ifdef DHOSMC_WITH_MPI
  MPI_Request req;
  MPI_Ibcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD, &req);
  wait(req, false);
#else
  (void)value;
  no_mpi();
#endif
}

void send_to_root(const World& world, int tag, const std::string& bytes) {
  if (!world.mpi) no_mpi();
#ifdef DHOSMC_WITH_MPI
  MPI_Send(bytes.data(), static_cast<int>(bytes.size()), MPI_CHAR, 0, tag, MPI_COMM_WORLD);
#else
  (void)tag, (void)bytes;
#endif
}

bool poll_message(const World& world, Message& m) {
  if (!world.mpi) return false;
#ifdef DHOSMC_WITH_MPI
  int flag = 0;
  MPI_Status st;
  MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st);
  if (!flag) return false;
  int count = 0;
  MPI_Get_count(&st, MPI_CHAR, &count);
  m.source = st.MPI_SOURCE;
  m.tag = st.MPI_TAG;
  m.bytes.assign(static_cast<std::size_t>(count), '\0');
  MPI_Recv(m.bytes.data(), count, MPI_CHAR, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD,
           MPI_STATUS_IGNORE);
  return true;
#else
  (void)m;
  return false;
#endif
}

}  // namespace dhosmc::cli
