#pragma once
// tactex sweep (experiment-runner issue): runs the trials of a sweep file (experiments/sweep.hpp) in
// worker processes and merges their summaries into CSV tables.
//
//   D/sweep.json              the sweep's trials (id, key, values, repetition, seed)
//   D/trials/ID/trial.json    one trial's status (ok / failed, its error, seconds), written last
//   D/trials/ID/run/          that trial's `tactex explore` output (summary.json, ...)
//   D/trials/ID/log.txt       what the worker printed
//   D/results.csv, steps.csv  `tactex sweep merge D`

#include <string>

namespace tactex {

struct SweepRunOptions {
  std::string spec;       // the sweep file
  std::string out;        // the sweep's folder
  int jobs = 1;           // worker processes at once
  int shard_index = -1;   // -1: all trials, or SLURM_ARRAY_TASK_ID / _COUNT when set
  int shard_count = 0;
  double timeout = 3600.0;  // s per trial; a trial over it is killed and recorded as failed
  std::string self;       // this executable (workers run `SELF sweep trial ...`)
  std::string validate() const;
};

struct SweepRunSummary {
  int trials = 0;         // in this shard
  int skipped = 0;        // already done (a re-run)
  int ok = 0, failed = 0;
  bool interrupted = false;  // SIGINT / SIGTERM: the workers were stopped, finished trials kept
  double seconds = 0.0;
};

/// Checks every trial's inputs first (InputError, nothing run), then runs the shard's trials not
/// yet done, `jobs` at a time, printing progress. A failed or timed-out trial is recorded and the
/// sweep goes on. On SIGINT / SIGTERM the workers are killed and it returns (interrupted).
SweepRunSummary runSweep(const SweepRunOptions& options);

/// One trial in this process (what a worker runs): its explore run into D/trials/ID/run, then
/// D/trials/ID/trial.json.
void runSweepTrial(const std::string& spec, const std::string& out, const std::string& id);

struct SweepSubmitOptions {
  std::string spec;        // the sweep file
  std::string out;         // the sweep folder, on a file system the nodes share
  int tasks = 1;           // array tasks (shards)
  int cpus_per_task = 1;   // each task runs this many workers
  std::string partition;   // "" the cluster's default
  std::string time_limit;  // sbatch --time ("" none)
  bool wait = false;       // sbatch --wait: return when the array has finished
  std::string self;        // this executable
  std::string validate() const;
};

/// Checks the sweep, writes OUT/slurm/sweep.sbatch (experiments/slurm/sweep.sbatch) and submits it
/// as an array of `tasks` shards with sbatch; returns the job id. Throws InputError when sbatch is
/// missing or refuses the job (its message), or on a bad sweep.
std::string submitSweep(const SweepSubmitOptions& options);

struct SweepMergeSummary {
  int trials = 0, ok = 0, failed = 0, missing = 0;
  size_t result_rows = 0, step_rows = 0;
};

/// results.csv (one row per trial and object: parameters, seed, status (the trial's: ok / failed /
/// missing), run_status (the exploration's), the run's scalars, the object's scalars with dotted
/// names) and steps.csv (one row per trial, object and step; the step's scalars as step.*). Columns
/// ending in _s are timings; everything else is deterministic. Written atomically.
SweepMergeSummary mergeSweep(const std::string& out);

}  // namespace tactex
