#include "solver/parallel/communicator.hpp"

#include <cstdlib>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#ifdef IBDEM_HAVE_MPI
#include <mpi.h>
#endif

namespace ibdem::parallel {

namespace {

bool g_started = false;  // this process called MPI_Init_thread (a Session of a launched process)

#ifdef IBDEM_HAVE_MPI
void check(int rc, const char* what) {
  if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI: ") + what + " failed");
}

int count_of(std::size_t n) {
  if (n > static_cast<std::size_t>(std::numeric_limits<int>::max()))
    throw std::runtime_error("MPI: a message of " + std::to_string(n) + " values is too long");
  return static_cast<int>(n);
}
#endif

}  // namespace

bool built_with_mpi() {
#ifdef IBDEM_HAVE_MPI
  return true;
#else
  return false;
#endif
}

bool launched_by_mpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v) != nullptr) return true;
  return false;
}

Session::Session(int& argc, char**& argv) {
#ifdef IBDEM_HAVE_MPI
  if (!launched_by_mpi()) return;
  int provided = 0;
  check(MPI_Init_thread(&argc, &argv, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
  g_started = true;
#else
  (void)argc;
  (void)argv;
#endif
}

Session::~Session() {
#ifdef IBDEM_HAVE_MPI
  if (g_started) MPI_Finalize();
  g_started = false;
#endif
}

int rank() {
#ifdef IBDEM_HAVE_MPI
  if (g_started) {
    int r = 0;
    MPI_Comm_rank(MPI_COMM_WORLD, &r);
    return r;
  }
#endif
  return 0;
}

int size() {
#ifdef IBDEM_HAVE_MPI
  if (g_started) {
    int n = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &n);
    return n;
  }
#endif
  return 1;
}

#ifdef IBDEM_HAVE_MPI
struct Exchange::Requests {
  std::vector<MPI_Request> r;
};
#else
struct Exchange::Requests {};
#endif

Exchange::Exchange() : requests_(std::make_unique<Requests>()) {}

Exchange::~Exchange() {
  try {
    wait();
  } catch (...) {
    abort_all(70);
  }
}

void Exchange::send(int to, int tag, const double* data, std::size_t n) {
#ifdef IBDEM_HAVE_MPI
  if (!g_started) throw std::logic_error("parallel::Exchange: MPI is not running");
  requests_->r.emplace_back();
  check(MPI_Isend(data, count_of(n), MPI_DOUBLE, to, tag, MPI_COMM_WORLD, &requests_->r.back()), "MPI_Isend");
#else
  (void)to, (void)tag, (void)data, (void)n;
  throw std::logic_error("parallel::Exchange: built without MPI");
#endif
}

void Exchange::receive(int from, int tag, double* data, std::size_t n) {
#ifdef IBDEM_HAVE_MPI
  if (!g_started) throw std::logic_error("parallel::Exchange: MPI is not running");
  requests_->r.emplace_back();
  check(MPI_Irecv(data, count_of(n), MPI_DOUBLE, from, tag, MPI_COMM_WORLD, &requests_->r.back()), "MPI_Irecv");
#else
  (void)from, (void)tag, (void)data, (void)n;
  throw std::logic_error("parallel::Exchange: built without MPI");
#endif
}

void Exchange::wait() {
#ifdef IBDEM_HAVE_MPI
  if (requests_->r.empty()) return;
  check(MPI_Waitall(static_cast<int>(requests_->r.size()), requests_->r.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
  requests_->r.clear();
#endif
}

bool Exchange::test() {
#ifdef IBDEM_HAVE_MPI
  if (requests_->r.empty()) return true;
  int done = 0;
  check(MPI_Testall(static_cast<int>(requests_->r.size()), requests_->r.data(), &done, MPI_STATUSES_IGNORE),
        "MPI_Testall");
  if (done) requests_->r.clear();
  return done != 0;
#else
  return true;
#endif
}

int broadcast_from_root(int value) {
#ifdef IBDEM_HAVE_MPI
  if (g_started) check(MPI_Bcast(&value, 1, MPI_INT, 0, MPI_COMM_WORLD), "MPI_Bcast");
#endif
  return value;
}

void all_gather(const std::vector<double>& mine, std::vector<std::vector<double>>& all) {
  const int n = size();
  all.resize(static_cast<std::size_t>(n));
  if (n == 1) {
    all[0] = mine;
    return;
  }
#ifdef IBDEM_HAVE_MPI
  const int count = count_of(mine.size());
  std::vector<int> counts(static_cast<std::size_t>(n)), displs(static_cast<std::size_t>(n), 0);
  check(MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Allgather");
  std::size_t total = 0;
  for (int r = 0; r < n; ++r) {
    displs[r] = count_of(total);
    total += static_cast<std::size_t>(counts[r]);
  }
  std::vector<double> flat(total);
  check(MPI_Allgatherv(mine.data(), count, MPI_DOUBLE, flat.data(), counts.data(), displs.data(), MPI_DOUBLE,
                       MPI_COMM_WORLD),
        "MPI_Allgatherv");
  for (int r = 0; r < n; ++r)
    all[r].assign(flat.begin() + displs[r], flat.begin() + displs[r] + counts[r]);
#endif
}

void abort_all(int code) {
#ifdef IBDEM_HAVE_MPI
  if (g_started) MPI_Abort(MPI_COMM_WORLD, code);
#endif
  std::exit(code);
}

}  // namespace ibdem::parallel
