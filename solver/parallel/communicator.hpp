#pragma once
// The processes of one run: MPI_COMM_WORLD when the process was started by an MPI launcher
// (mpirun, mpiexec, srun), a single process otherwise.  A build without MPI (IBDEM_HAVE_MPI
// undefined) has only the single process; everything below then is the one-process case.
//
// Only what a distributed run needs: who am I, point-to-point exchange of double buffers that
// completes together (the halo, the gather of the blocks), and one broadcast of an int (the
// root's verdict after each step, so that every process ends the run when the root does).

#include <cstddef>
#include <memory>
#include <vector>

namespace ibdem::parallel {

// True if this build can run on several processes.
bool built_with_mpi();
// True if the environment says a launcher started this process as one rank of a job: Open MPI
// (OMPI_COMM_WORLD_SIZE), PMIx (PMIX_RANK, srun --mpi=pmix) or PMI (PMI_SIZE, srun --mpi=pmi2).
bool launched_by_mpi();

// Starts MPI for its lifetime if launched_by_mpi() and built_with_mpi() (threads: funneled, the
// OpenMP regions make no MPI calls), and finalises it at the end.  Otherwise does nothing, so
// that a run started on its own never touches MPI.  One per process, in main().
class Session {
 public:
  Session(int& argc, char**& argv);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;
};

// This process's rank and the number of processes (0 and 1 outside a Session that started MPI).
int rank();
int size();
inline bool is_root() { return rank() == 0; }

// Non-blocking sends and receives of double buffers, completed together by wait() (or the
// destructor).  The buffers must stay alive and untouched until then.  Tags tell apart the
// messages between one pair of ranks.
class Exchange {
 public:
  Exchange();
  ~Exchange();
  Exchange(const Exchange&) = delete;
  Exchange& operator=(const Exchange&) = delete;
  void send(int to, int tag, const double* data, std::size_t n);
  void receive(int from, int tag, double* data, std::size_t n);
  void wait();
  // Lets the messages in flight move on (MPI progresses them only inside its calls); true once
  // all have completed.
  bool test();

 private:
  struct Requests;
  std::unique_ptr<Requests> requests_;
};

// Root's value, on every rank (collective).
int broadcast_from_root(int value);
// Every rank's `mine`, by rank, on every rank (collective; the sizes may differ).
void all_gather(const std::vector<double>& mine, std::vector<std::vector<double>>& all);
// Ends every process of the job with `code` (MPI_Abort); std::exit(code) without MPI.
[[noreturn]] void abort_all(int code);

// A rank that ends while the others run (killed, or crashed) leaves them waiting in MPI until
// the launcher ends the job (mpirun sends them SIGTERM, then SIGKILL). learn_peers() records every
// rank's process id and host (collective: every rank calls it once, after the Session started
// MPI; on one process it records nothing). Then, async-signal-safely (from a signal handler),
// lost_rank() is the lowest rank on this rank's host whose process is gone (no such process, or
// a zombie), -1 if none is or the peers are not known; and reports_loss() says whether this rank
// is the one to report it: the lowest rank on its host still alive, so that the job says it once
// (ranks on other hosts cannot be seen from here).
void learn_peers();
int lost_rank();
bool reports_loss();
// The number of ranks learn_peers() recorded (async-signal-safe; 0 before it).
int known_peers();

}  // namespace ibdem::parallel
