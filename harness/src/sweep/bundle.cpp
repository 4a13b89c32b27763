#include "sweep/bundle.hpp"

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "text_file.hpp"
#include "yaml_reader.hpp"

namespace hil::harness::sweep {
namespace {

namespace fs = std::filesystem;

/// The file's folder resolved (symlinks followed, as the system does for "dir/../x"), with the name
/// it was given: a symlinked file keeps its own name (the sweep's default name is its stem).
fs::path resolved(const fs::path& p) {
  std::error_code ec;
  const fs::path abs = fs::absolute(p, ec);
  if (ec) throw InputError(p.string() + ": cannot resolve: " + ec.message());
  const fs::path dir = fs::canonical(abs.parent_path(), ec);
  if (ec) throw InputError(p.string() + ": cannot resolve its folder: " + ec.message());
  return dir / abs.filename();
}

void strings_of(const YAML::Node& n, std::set<std::string>& out) {
  if (n.IsScalar()) {
    out.insert(n.Scalar());
  } else if (n.IsSequence()) {
    for (const auto& c : n) strings_of(c, out);
  } else if (n.IsMap()) {
    for (const auto& kv : n) strings_of(kv.second, out);
  }
}

fs::path common_folder(const std::vector<fs::path>& files) {
  fs::path root = files.front().parent_path();
  for (const auto& f : files) {
    const fs::path d = f.parent_path();
    fs::path common;
    auto a = root.begin(), b = d.begin();
    for (; a != root.end() && b != d.end() && *a == *b; ++a, ++b) common /= *a;
    root = common;
  }
  return root;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace

Bundle plan_bundle(const SweepSpec& spec, const Expansion& ex) {
  Bundle b;
  if (fs::path(spec.base).is_absolute()) {
    // An absolute base stays where it is (as do the files named relative to it): only the sweep file.
    const fs::path f = resolved(spec.file);
    b.files.push_back({f.string(), f.filename().string()});
    b.sweep_rel = b.files.front().rel;
    return b;
  }
  std::vector<fs::path> files{resolved(spec.file), resolved(spec.base_path)};
  // Data files: string values naming a file relative to the base scenario's folder.
  const fs::path base_dir = fs::path(spec.base_path).parent_path();
  std::set<std::string> strings;
  for (const auto& r : ex.runs) {
    try {
      strings_of(YAML::Load(r.scenario_text), strings);
    } catch (const YAML::Exception&) {
      // The scenario was loaded by the scenario loader already; nothing more to find here.
    }
  }
  std::set<fs::path> data;
  for (const auto& s : strings) {
    if (s.empty() || s.size() > 4096 || s.find_first_of("\n\r") != std::string::npos) continue;
    const fs::path p(s);
    if (p.is_absolute()) continue;
    std::error_code ec;
    const fs::path candidate = base_dir / p;
    if (!fs::is_regular_file(candidate, ec)) continue;
    const fs::path f = resolved(candidate);
    if (f != files[0] && f != files[1]) data.insert(f);
  }
  files.insert(files.end(), data.begin(), data.end());
  const fs::path root = common_folder(files);
  for (const auto& f : files) b.files.push_back({f.string(), f.lexically_relative(root).generic_string()});
  b.sweep_rel = b.files.front().rel;
  return b;
}

void write_bundle(const Bundle& b, const std::string& dir) {
  for (const auto& f : b.files) {
    const fs::path to = fs::path(dir) / f.rel;
    fs::create_directories(to.parent_path());
    write_file_atomically(to.string(), read_all(f.source));
  }
}

}  // namespace hil::harness::sweep
