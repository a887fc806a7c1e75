// The grasplmi command: parse the command line, read the problem, call the
// library, print its JSON. Bad input exits 2 with one message on stderr and
// nothing on stdout.
#include <CLI/CLI.hpp>
#include <fstream>
#include <iostream>
#include <iterator>
#include <sstream>

#include "grasplmi/problem.hpp"
#include "grasplmi/report.hpp"

namespace {

constexpr int kBadInput = 2;

std::string read_input(const std::string& path) {
  if (path == "-") {
    std::ostringstream s;
    s << std::cin.rdbuf();
    return s.str();
  }
  std::ifstream f(path, std::ios::binary);
  if (!f) throw grasplmi::ProblemError("", "cannot read problem file '" + path + "'");
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

grasplmi::GraspProblem load(const std::string& path) {
  std::vector<std::string> warnings;
  grasplmi::GraspProblem p = grasplmi::parse_problem(read_input(path), &warnings);
  for (const auto& w : warnings) std::cerr << "warning: " << w << "\n";
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "grasplmi: grasp analysis as linear matrix inequality problems (Han, Trinkle, Li 2000).\n"
      "Reads a grasp problem (JSON, see the spec) and prints one JSON object on stdout.\n"
      "Exit status: 0 when the problem was analysed (whatever the verdict), 2 on bad input."};
  app.require_subcommand(1);
  app.set_version_flag("--version", "grasplmi 0.1.0");

  std::string file;
  auto* inspect = app.add_subcommand(
      "inspect",
      "Print the grasp model: m, rank and singular values of the grasp map G, G itself, an orthonormal\n"
      "null-space basis (m rows), each contact's frame (t1, t2, n), position, model and LMI block size.");
  inspect->add_option("FILE", file, "problem file (JSON), or - for standard input")->required();

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }

  try {
    if (inspect->parsed()) {
      std::cout << grasplmi::inspect_json(load(file)) << "\n";
    }
  } catch (const grasplmi::ProblemError& e) {
    std::cerr << "error: " << e.what() << "\n";
    return kBadInput;
  }
  return 0;
}
