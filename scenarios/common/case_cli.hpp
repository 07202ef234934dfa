#pragma once
// What every runner shares: `ibsph run`, `ibsph check` and the scenario binaries. The run flags
// (output folder, resume, threads, checkpoints, progress), flags that set case keys (their help,
// unit and rule taken from the key's description), and running a case with the failures mapped
// to exit codes: 2 bad input (refused before anything is written), 3 blow-up, 130 / 143 stopped
// by SIGINT / SIGTERM with a checkpoint, 1 anything else.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "engine/parameter_table.hpp"
#include "engine/run_driver.hpp"

namespace ibsph::cli {

inline constexpr int exit_bad_input = 2;

// The flags about the run rather than the case: they may differ when a run is resumed.
struct RunFlags {
  std::filesystem::path out;  // --out (default: NAME_out, NAME the case's name)
  std::string resume;         // --resume DIR
  int threads = 0;            // 0: OpenMP's default
  double checkpoint_interval = 0;
  bool overwrite = false;
  bool quiet = false;
  int64_t debug_stop_after_steps = 0;  // hidden (tests): raise SIGINT after this step
  std::vector<std::string> overrides;  // --set PATH=VALUE, applied in order
};
void add_run_flags(CLI::App& app, RunFlags& flags);

// Flags that set keys of the case. A flag bound with key() gets its help text, unit and type from
// the key's description and its default from `base` (the case it edits, if known); a value given
// on the command line is applied to the case as an override. Messages about a key that a flag set
// are given in the flag's terms ("--dx 0.0005: only 2.5 particles per radius ...").
class CaseFlags {
 public:
  CaseFlags(CLI::App& app, const json* base) : app_(app), base_(base) {}
  // --flag VALUE sets `key` (a number, name, integer or true/false, as the key is), times `scale`
  // for numbers. "gravity_m_s2[1]" addresses a component.
  void key(const std::string& flag, const std::string& key, double scale = 1);
  // The common case flags: end time, output intervals, vtk, the solid method and its options,
  // the neighbour skin and the debug time-step factor.
  void common();
  // The flags the paper's scenario binaries share: --dx, --c, --shifting, --beta, --shifting-a,
  // --alpha, --rho-f and --rho-s (the first body's density).
  void scenario_numerics();
  // A flag the caller handles itself (a scenario's geometry in units of its own): say which keys
  // it sets, for messages.
  void maps_to(const std::string& flag, const std::vector<std::string>& keys);
  // After parsing: the values given, applied to `case_json` in the order the flags were declared.
  void apply(json& case_json) const;
  // `e`'s message, in terms of the flag that set its key when one did.
  [[nodiscard]] std::string message(const ParameterError& e) const;

 private:
  struct Bound {
    std::string flag, key;
    double scale = 1;
    ValueType type = ValueType::real;
    double number = 0;
    std::string text;
    int integer = 0;
    bool flag_value = false;
  };
  CLI::App& app_;
  const json* base_;
  std::vector<std::unique_ptr<Bound>> bound_;
  std::map<std::string, std::string> key_to_flag_;
};

// A scenario's own flag (not a case key) must be positive and finite; ParameterError otherwise.
void require_positive(const std::string& flag, double value);

// Reads `root` (overrides applied) as a case, checks it and builds it; refuses the output folder
// and the thread count when they cannot work; runs it to its end. Everything that can be refused
// is refused before anything is written. `default_name` names the case when it has no name.
// `flags_in_messages` (may be null) rewords messages about keys that flags set.
int run_case(json root, const std::string& default_name, const RunFlags& flags, const CaseFlags* flags_in_messages);
// Reads and checks like run_case, builds the particles, and prints the resolved case on stdout and
// a summary (particles, memory, first time step) on stderr. Writes nothing.
int check_case_only(json root, const std::string& default_name, const CaseFlags* flags_in_messages);

// Parses the command line, then runs `body`, with failures mapped to exit codes; a
// ParameterError worded by `flags_in_messages` when given.
int guarded_main(CLI::App& app, int argc, char** argv, const std::function<int()>& body,
                 const CaseFlags* flags_in_messages = nullptr);

}  // namespace ibsph::cli
