// docs_check_links ROOT [--max-readme-lines N] [--pending PAGE]...: checks the project's documentation.
//
// - Every relative link in ROOT/README.md and ROOT/docs/*.md ([text](target), ![alt](target), and
//   reference definitions "[name]: target") must point to a file or folder that exists inside ROOT,
//   and a "#anchor" must name a heading of the target Markdown file (the same file for "#anchor"
//   alone). Anchors follow GitHub's rule: the heading text lower-cased, inline-code backticks and
//   punctuation dropped, spaces turned into hyphens, and "-1", "-2", ... appended to repeats.
// - Links inside fenced code blocks and inline code are not links; absolute URLs (a scheme such as
//   https: or mailto:) are not checked.
// - ROOT/README.md must not have more than N lines (default 300): it is the front door, the rest of
//   the documentation lives in docs/.
//
// Prints one line per problem, "FILE:LINE: reason" (FILE relative to ROOT), and exits 1 if there is
// any; 0 when everything holds ("docs: N links in M files, all resolve"); 2 for bad usage.
#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

namespace fs = std::filesystem;

namespace {

// Pages that other branches of the project are adding at the same time as the pages that link to
// them: a link to one of these passes while the file does not exist, and is checked like any other
// (file and anchor) as soon as it does. Remove an entry once its page is in. (--pending PAGE adds
// one for a single run: the self-test's fixture uses it.)
const std::set<std::string> kPendingPages = {};

struct Link {
  int line = 0;
  std::string target;
};

struct Page {
  std::vector<std::string> lines;
  std::vector<Link> links;
  std::set<std::string> anchors;
};

bool starts_with_fence(std::string_view l, std::string& fence) {
  std::size_t i = 0;
  while (i < l.size() && i < 3 && l[i] == ' ') ++i;
  const std::string_view rest = l.substr(i);
  for (const char* f : {"```", "~~~"}) {
    if (rest.substr(0, 3) == f) {
      fence = f;
      return true;
    }
  }
  return false;
}

// The bytes of the UTF-8 punctuation and symbols that appear in headings and that GitHub's anchor
// rule drops (it keeps letters, marks, numbers, '_', '-' and spaces).
bool is_dropped_multibyte(std::string_view s, std::size_t& len) {
  static const char* const kDropped[] = {"\u2014", "\u2013", "\u2018", "\u2019", "\u201c", "\u201d", "\u2026",
                                         "\u2192", "\u2190", "\u2194", "\u21d2", "\u00d7", "\u00b7", "\u2212",
                                         "\u2248", "\u2264", "\u2265", "\u00b0", "\u00a7", "\u00ab", "\u00bb",
                                         "\u2022", "\u00a0", "\u2260", "\u221a", "\u00b1"};
  for (const char* d : kDropped) {
    const std::string_view dv(d);
    if (s.substr(0, dv.size()) == dv) {
      len = dv.size();
      return true;
    }
  }
  return false;
}

std::string slug(std::string_view heading) {
  std::string out;
  for (std::size_t i = 0; i < heading.size();) {
    const auto c = static_cast<unsigned char>(heading[i]);
    if (c >= 0x80) {
      std::size_t len = 0;
      if (is_dropped_multibyte(heading.substr(i), len)) {
        i += len;
        continue;
      }
      out.push_back(heading[i++]);  // other non-ASCII bytes: letters (µ, é, ...), kept as they are
      continue;
    }
    if (std::isalnum(c))
      out.push_back(static_cast<char>(std::tolower(c)));
    else if (c == ' ')
      out.push_back('-');
    else if (c == '-' || c == '_')
      out.push_back(static_cast<char>(c));
    ++i;
  }
  return out;
}

// The heading text of an ATX heading line ("## Text ##"), or nothing.
bool heading_text(std::string_view l, std::string& text) {
  std::size_t i = 0;
  while (i < l.size() && i < 3 && l[i] == ' ') ++i;
  std::size_t n = 0;
  while (i + n < l.size() && l[i + n] == '#') ++n;
  if (n == 0 || n > 6) return false;
  if (i + n < l.size() && l[i + n] != ' ' && l[i + n] != '\t') return false;
  std::string t(l.substr(std::min(l.size(), i + n)));
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t' || t.back() == '\r')) t.pop_back();
  while (!t.empty() && t.back() == '#') t.pop_back();  // closing sequence
  while (!t.empty() && t.back() == ' ') t.pop_back();
  std::size_t b = 0;
  while (b < t.size() && t[b] == ' ') ++b;
  text = t.substr(b);
  return true;
}

// Removes inline code spans (`...`, ``...``) from a line.
std::string without_code_spans(std::string_view l) {
  std::string out;
  for (std::size_t i = 0; i < l.size();) {
    if (l[i] != '`') {
      out.push_back(l[i++]);
      continue;
    }
    std::size_t n = 0;
    while (i + n < l.size() && l[i + n] == '`') ++n;
    const std::string ticks(n, '`');
    const std::size_t close = l.find(ticks, i + n);
    if (close == std::string_view::npos) {  // an unmatched backtick is literal
      out.append(ticks);
      i += n;
      continue;
    }
    out.push_back(' ');
    i = close + n;
  }
  return out;
}

void collect_links(std::string_view l, int line, std::vector<Link>& links) {
  // Reference definition: [name]: target
  {
    std::size_t i = 0;
    while (i < l.size() && i < 3 && l[i] == ' ') ++i;
    if (i < l.size() && l[i] == '[') {
      const std::size_t close = l.find("]:", i);
      if (close != std::string_view::npos && l.find(']', i) == close) {
        std::size_t t = close + 2;
        while (t < l.size() && l[t] == ' ') ++t;
        std::size_t e = t;
        while (e < l.size() && l[e] != ' ') ++e;
        if (e > t) links.push_back({line, std::string(l.substr(t, e - t))});
        return;
      }
    }
  }
  // Inline links and images: ](target) or ](target "title")
  for (std::size_t p = l.find("]("); p != std::string_view::npos; p = l.find("](", p + 2)) {
    std::size_t t = p + 2;
    std::size_t e = t;
    if (t < l.size() && l[t] == '<') {  // ](<target with spaces>)
      e = l.find('>', t);
      if (e == std::string_view::npos) continue;
      links.push_back({line, std::string(l.substr(t + 1, e - t - 1))});
      continue;
    }
    int depth = 0;
    while (e < l.size() && l[e] != ' ' && !(l[e] == ')' && depth == 0)) {
      if (l[e] == '(') ++depth;
      if (l[e] == ')') --depth;
      ++e;
    }
    if (e > t) links.push_back({line, std::string(l.substr(t, e - t))});
  }
}

bool read_page(const fs::path& path, Page& page) {
  std::ifstream in(path);
  if (!in) return false;
  std::string l;
  std::string fence;
  bool in_fence = false;
  std::map<std::string, int> seen;
  int n = 0;
  while (std::getline(in, l)) {
    ++n;
    page.lines.push_back(l);
    std::string f;
    if (starts_with_fence(l, f)) {
      if (!in_fence) {
        in_fence = true;
        fence = f;
      } else if (f == fence) {
        in_fence = false;
      }
      continue;
    }
    if (in_fence) continue;
    std::string text;
    if (heading_text(l, text)) {
      const std::string base = slug(text);  // backticks are punctuation: code text is kept
      const int k = seen[base]++;
      page.anchors.insert(k == 0 ? base : base + "-" + std::to_string(k));
    }
    collect_links(without_code_spans(l), n, page.links);
  }
  return true;
}

std::string relative_to(const fs::path& p, const fs::path& root) {
  return p.lexically_relative(root).generic_string();
}

bool has_scheme(std::string_view t) {
  if (t.substr(0, 2) == "//") return true;
  std::size_t i = 0;
  while (i < t.size() &&
         (std::isalnum(static_cast<unsigned char>(t[i])) || t[i] == '+' || t[i] == '.' || t[i] == '-'))
    ++i;
  return i > 0 && i < t.size() && t[i] == ':' && std::isalpha(static_cast<unsigned char>(t[0]));
}

// Undoes %XX escapes (a link to "a%20b.md" names "a b.md").
std::string percent_decoded(std::string_view s) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] == '%' && i + 2 < s.size() && std::isxdigit(static_cast<unsigned char>(s[i + 1])) &&
        std::isxdigit(static_cast<unsigned char>(s[i + 2]))) {
      out.push_back(static_cast<char>(std::stoi(std::string(s.substr(i + 1, 2)), nullptr, 16)));
      i += 2;
    } else {
      out.push_back(s[i]);
    }
  }
  return out;
}

int usage() {
  std::fprintf(stderr, "usage: docs_check_links ROOT [--max-readme-lines N] [--pending PAGE]...\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  std::size_t max_readme_lines = 300;
  std::set<std::string> pending = kPendingPages;
  for (int i = 2; i < argc; i += 2) {
    const std::string_view opt = argv[i];
    if (i + 1 >= argc) return usage();
    if (opt == "--max-readme-lines") {
      char* end = nullptr;
      const long v = std::strtol(argv[i + 1], &end, 10);
      if (end == argv[i + 1] || *end != '\0' || v < 1) return usage();
      max_readme_lines = static_cast<std::size_t>(v);
    } else if (opt == "--pending") {
      pending.insert(argv[i + 1]);
    } else {
      return usage();
    }
  }
  std::error_code ec;
  const fs::path root = fs::canonical(argv[1], ec);
  if (ec || !fs::is_directory(root)) {
    std::fprintf(stderr, "docs_check_links: %s: not a folder\n", argv[1]);
    return 2;
  }

  std::vector<fs::path> files;
  if (fs::is_regular_file(root / "README.md")) files.push_back(root / "README.md");
  if (fs::is_directory(root / "docs")) {
    std::vector<fs::path> docs;
    for (const auto& e : fs::directory_iterator(root / "docs"))
      if (e.is_regular_file() && e.path().extension() == ".md") docs.push_back(e.path());
    std::sort(docs.begin(), docs.end());
    files.insert(files.end(), docs.begin(), docs.end());
  }
  if (files.empty()) {
    std::fprintf(stderr, "docs_check_links: no README.md and no docs/*.md under %s\n", argv[1]);
    return 2;
  }

  std::map<fs::path, Page> pages;  // every Markdown file read, by its normalised path
  auto page_of = [&](const fs::path& p) -> const Page* {
    auto it = pages.find(p);
    if (it != pages.end()) return &it->second;
    Page page;
    if (!read_page(p, page)) return nullptr;
    return &pages.emplace(p, std::move(page)).first->second;
  };

  std::vector<std::string> problems;
  std::size_t checked = 0;
  for (const fs::path& file : files) {
    const Page* page = page_of(file);
    const std::string name = relative_to(file, root);
    if (page == nullptr) {
      problems.push_back(name + ": cannot be read");
      continue;
    }
    if (name == "README.md" && page->lines.size() > max_readme_lines)
      problems.push_back(name + ":" + std::to_string(page->lines.size()) + ": " +
                         std::to_string(page->lines.size()) + " lines, more than " +
                         std::to_string(max_readme_lines) + ": move the detail into docs/");
    for (const Link& link : page->links) {
      const std::string where = name + ":" + std::to_string(link.line) + ": link '" + link.target + "': ";
      if (has_scheme(link.target)) continue;
      ++checked;
      const std::size_t hash = link.target.find('#');
      const std::string path_part = percent_decoded(link.target.substr(0, hash));
      const std::string anchor = hash == std::string::npos ? "" : link.target.substr(hash + 1);
      if (!path_part.empty() && path_part[0] == '/') {
        problems.push_back(where + "an absolute path; link relative to the file");
        continue;
      }
      const fs::path target = path_part.empty() ? file : (file.parent_path() / path_part).lexically_normal();
      const std::string target_name = relative_to(target, root);
      if (target_name == ".." || target_name.rfind("../", 0) == 0) {
        problems.push_back(where + "points outside the repository");
        continue;
      }
      std::string t = target_name;
      while (t.size() > 1 && t.back() == '/') t.pop_back();
      if (!fs::exists(target)) {
        if (pending.count(t) == 0) problems.push_back(where + t + " does not exist");
        continue;
      }
      if (anchor.empty()) continue;
      if (target.extension() != ".md" || !fs::is_regular_file(target)) {
        problems.push_back(where + "an anchor into " + t + ", which is not a Markdown file");
        continue;
      }
      const Page* tp = page_of(target);
      if (tp == nullptr) {
        problems.push_back(where + t + " cannot be read");
      } else if (tp->anchors.count(percent_decoded(anchor)) == 0) {
        problems.push_back(where + "no heading '#" + anchor + "' in " + t);
      }
    }
  }
  for (const auto& p : problems) std::printf("%s\n", p.c_str());
  if (!problems.empty()) {
    std::printf("docs: %zu problem%s in %zu files\n", problems.size(), problems.size() == 1 ? "" : "s",
                files.size());
    return 1;
  }
  std::printf("docs: %zu links in %zu files, all resolve; README.md within %zu lines\n", checked,
              files.size(), max_readme_lines);
  return 0;
}
