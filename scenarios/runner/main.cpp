// build/bin/ibsph: the case runner.
//   ibsph run CASE.json [--out DIR] [--set PATH=VALUE ...] [run flags]   run any case
//   ibsph check CASE.json [--set PATH=VALUE ...]                          validate it, print the
//                                                                         resolved case, run nothing
//   ibsph keys                                                           every key of the format
// The case format: docs/case-format.md. Exit codes: 0 done, 1 failure, 2 bad input (nothing
// written), 3 blow-up, 130 / 143 stopped by SIGINT / SIGTERM with a checkpoint.
#include <CLI/CLI.hpp>

#include <cstdio>
#include <filesystem>
#include <iostream>

#include "engine/case_reader.hpp"
#include "engine/case_schema.hpp"
#include "scenarios/common/case_cli.hpp"

using namespace ibsph;

namespace {

// A table cell: '|' escaped, so that "|rho/rho0 - 1|" stays in its cell.
std::string cell(const std::string& text) {
  std::string out;
  for (const char ch : text) out += ch == '|' ? std::string("\\|") : std::string(1, ch);
  return out;
}

void print_keys() {
  std::string section = "-";
  for (const auto& k : case_key_reference()) {
    if (k.section != section) {
      section = k.section;
      std::cout << "\n### " << (section.empty() ? "top level" : "`" + section + "`") << "\n\n"
                << "| key | unit | type | default | rule | meaning |\n|---|---|---|---|---|---|\n";
    }
    std::cout << "| `" << k.key << "` | " << cell(k.unit) << " | " << cell(k.type) << " | " << cell(k.default_text)
              << " | " << cell(k.rule) << " | " << cell(k.doc) << " |\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"ibsph: rigid bodies in viscous flow with weakly compressible SPH. Runs and checks case files "
               "(docs/case-format.md)."};
  app.require_subcommand(1);

  std::string run_file;
  CLI::App* run = app.add_subcommand("run", "run a case file into an output folder");
  run->add_option("case", run_file, "the case file (JSON with comments; a run.json stands for its case)")->required();
  cli::RunFlags run_flags;
  cli::add_run_flags(*run, run_flags);
  cli::CaseFlags run_case_flags(*run, nullptr);
  run_case_flags.common();

  std::string check_file;
  std::vector<std::string> check_overrides;
  CLI::App* check = app.add_subcommand("check", "validate a case file and print it resolved (every default "
                                                "filled in) on stdout, with a summary on stderr; runs nothing");
  check->add_option("case", check_file, "the case file")->required();
  check->add_option("--set", check_overrides, "override one key: PATH=VALUE (repeatable)");

  app.add_subcommand("keys", "print every key of the case format (Markdown tables, as in docs/case-format.md)");

  const cli::CaseFlags* named = &run_case_flags;
  return cli::guarded_main(
      app, argc, argv,
      [&]() -> int {
        if (app.got_subcommand("keys")) {
          print_keys();
          return 0;
        }
        if (app.got_subcommand("check")) {
          json root = load_case_file(check_file);
          for (const auto& o : check_overrides) apply_override(root, o);
          return cli::check_case_only(root, std::filesystem::path(check_file).stem().string(), nullptr);
        }
        json root = load_case_file(run_file);
        run_case_flags.apply(root);
        return cli::run_case(root, std::filesystem::path(run_file).stem().string(), run_flags, named);
      },
      named);
}
