#pragma once
// Checkpoints of a run (OUT/checkpoint.bin, solver/core/archive.hpp), what the runners that write
// them share (verification/run/coupled_run.cpp, lattice_loop.hpp): a section of the runner's own,
// the case document after overrides (without run.checkpoint_interval, which may change between the
// parts of a run), the last completed step, then the runner's state.  Resuming compares the case
// with the stored one first and names the first key that differs.

#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "solver/core/archive.hpp"
#include "solver/core/units.hpp"
#include "verification/run/case.hpp"
#include "verification/run/errors.hpp"
#include "verification/run/loop.hpp"
#include "verification/run/runner.hpp"

namespace ibdem {

// The case document a checkpoint stores.
json checkpointed_case(const CaseSpec& c);

// A checkpoint's start: the runner's section, the case document and the last completed step.
Archive checkpoint_start(const CaseSpec& c, const char* section, int version, long step);

// The series rows so far (their count, then each row), and back; more rows than a run of `steps`
// steps can write is a damaged checkpoint.
void put_rows(Archive& ar, const TimeSeries& series);
void get_rows(Reader& in, long steps, TimeSeries& series);

// Where a resumed run starts: the checkpoint, its case compared with this one, and its step.
// A checkpoint that does not read (ArchiveError) is bad input, named by its file.
struct ResumePoint {
  std::string bytes;
  std::optional<Reader> in;
  long step = 0;
};

InputError archive_failure(const Checkpointing& ckpt, const ArchiveError& e);

// Reads ckpt.file, its section (`section`, `version`), the case (refused if it differs from c)
// and the step (within [0, steps]); r.in is left after the step.
void open_checkpoint(const CaseSpec& c, const Checkpointing& ckpt, long steps, const char* section, int version,
                     ResumePoint& r);

// The runner's state from the checkpoint of a resumed run (load(reader), r.in set by
// open_checkpoint), or a fresh start (start()); a checkpoint that does not read is bad input
// naming its file.
template <class Load, class Start>
void resume_or_start(const Checkpointing& ckpt, ResumePoint& r, Load&& load, Start&& start) {
  if (!r.in) {
    start();
    return;
  }
  try {
    load(*r.in);
  } catch (const ArchiveError& e) {
    throw archive_failure(ckpt, e);
  }
}

// Steps between checkpoints (0: none).
long checkpoint_every(const Checkpointing& ckpt, const LatticeUnits& u);

// Test hook (tests/verification/resume_test.cpp): IBDEM_STOP_AT_STEP=K acts as if SIGTERM
// arrived during step K, so that a test can stop a run at a chosen step.
class StopAtStep : public Observer {
 public:
  StopAtStep();
  void after_step(long step, long) override;

 private:
  long step_ = -1;
};

// Checkpoints every `every` steps (0: none) before the last, and at a stop request: save(step)
// writes the file.
class Checkpointer : public Observer {
 public:
  Checkpointer(std::function<void(long)> save, const std::filesystem::path& file, long every, const LatticeUnits& u)
      : save_(std::move(save)), file_(file), every_(every), u_(u) {}
  void after_step(long step, long last) override;
  void interrupted(long step) override;

 private:
  std::function<void(long)> save_;
  std::filesystem::path file_;
  long every_;
  const LatticeUnits& u_;
  bool saved_ = false;
};

}  // namespace ibdem
