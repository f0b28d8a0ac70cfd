#include "dynkern/io/csv.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstring>
#include <optional>
#include <string_view>

#include "dynkern/core/error.hpp"
#include "dynkern/core/limits.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "io/csv_lines.hpp"

namespace dynkern {

namespace {

// Read-only view of a whole file (memory-mapped; empty files have no mapping).
class MappedFile {
 public:
  explicit MappedFile(const std::string& path) {
    fd_ = detail::open_regular_file(path, size_);
    if (size_ > 0) {
      void* p = ::mmap(nullptr, size_, PROT_READ, MAP_PRIVATE, fd_, 0);
      if (p == MAP_FAILED) {
        ::close(fd_);
        throw IoError("cannot read '" + path + "': " + std::strerror(errno));
      }
      data_ = static_cast<const char*>(p);
    }
  }
  ~MappedFile() {
    if (data_ != nullptr) ::munmap(const_cast<char*>(data_), size_);
    if (fd_ >= 0) ::close(fd_);
  }
  MappedFile(const MappedFile&) = delete;
  MappedFile& operator=(const MappedFile&) = delete;
  std::string_view view() const { return {data_, size_}; }

 private:
  int fd_ = -1;
  const char* data_ = nullptr;
  std::size_t size_ = 0;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

bool is_blank(std::string_view text) { return text.find_first_not_of(" \t\r\n") == std::string_view::npos; }

enum class Kind { Q = 0, Qd = 1, Qdd = 2, Tau = 3, X = 4, Y = 5 };  // X, Y: general data (SPEC §9)

bool is_general(Kind k) { return k == Kind::X || k == Kind::Y; }

// Parses "q12" / "qd3" / "qdd1" / "tau7" / "x4" / "y2" into (kind, 1-based index).
std::optional<std::pair<Kind, int>> parse_column_name(std::string_view name) {
  Kind kind;
  if (name.starts_with("qdd")) {
    kind = Kind::Qdd;
    name.remove_prefix(3);
  } else if (name.starts_with("qd")) {
    kind = Kind::Qd;
    name.remove_prefix(2);
  } else if (name.starts_with("q")) {
    kind = Kind::Q;
    name.remove_prefix(1);
  } else if (name.starts_with("tau")) {
    kind = Kind::Tau;
    name.remove_prefix(3);
  } else if (name.starts_with("x") || name.starts_with("y")) {
    kind = name.front() == 'x' ? Kind::X : Kind::Y;
    name.remove_prefix(1);
  } else {
    return std::nullopt;
  }
  if (name.empty() || name.front() == '0') return std::nullopt;
  int index = 0;
  const auto r = std::from_chars(name.data(), name.data() + name.size(), index);
  if (r.ec != std::errc() || r.ptr != name.data() + name.size() || index < 1) return std::nullopt;
  return std::make_pair(kind, index);
}

const char* kind_prefix(Kind k) {
  switch (k) {
    case Kind::Q: return "q";
    case Kind::Qd: return "qd";
    case Kind::Qdd: return "qdd";
    case Kind::Tau: return "tau";
    case Kind::X: return "x";
    case Kind::Y: return "y";
  }
  return "?";
}

struct ParseError {
  std::size_t line = SIZE_MAX;  // 1-based file line
  std::string message;
};

void append_number(std::string& out, double v) {
  char buffer[32];
  const auto r = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::general, 17);
  out.append(buffer, r.ptr);
}

}  // namespace

std::vector<std::string> general_header(int inputs, int outputs) {
  std::vector<std::string> header;
  for (int i = 1; i <= inputs; ++i) header.push_back("x" + std::to_string(i));
  for (int i = 1; i <= outputs; ++i) header.push_back("y" + std::to_string(i));
  return header;
}

std::vector<std::string> dataset_header(int dof, bool with_tau) {
  std::vector<std::string> header;
  for (const char* prefix : {"q", "qd", "qdd"}) {
    for (int i = 1; i <= dof; ++i) header.push_back(prefix + std::to_string(i));
  }
  if (with_tau) {
    for (int i = 1; i <= dof; ++i) header.push_back("tau" + std::to_string(i));
  }
  return header;
}

Dataset read_dataset_csv(const std::string& path, TauColumns tau_mode) {
  MappedFile file(path);
  return parse_dataset_csv(file.view(), path, tau_mode);
}

namespace {

// The lines of a text, by their start offsets (the last one's newline, if
// any, excluded; an empty text has none).
class Lines {
 public:
  explicit Lines(std::string_view text) : text_(text) {
    if (text.empty()) return;
    starts_.reserve(text.size() / 64 + 2);
    starts_.push_back(0);
    for (std::size_t pos = 0;;) {
      const void* nl = std::memchr(text.data() + pos, '\n', text.size() - pos);
      if (nl == nullptr) break;
      pos = static_cast<std::size_t>(static_cast<const char*>(nl) - text.data()) + 1;
      if (pos < text.size()) starts_.push_back(pos);
    }
  }
  std::size_t size() const { return starts_.size(); }
  std::string_view operator[](std::size_t i) const {
    const std::size_t begin = starts_[i];
    std::size_t end = i + 1 < starts_.size() ? starts_[i + 1] - 1 : text_.size();
    if (end > begin && text_[end - 1] == '\n') --end;  // the last line's newline
    return text_.substr(begin, end - begin);
  }
  /// Lines left after dropping trailing blank ones, keeping at least `keep`.
  std::size_t without_trailing_blank(std::size_t keep) const {
    std::size_t count = size();
    while (count > keep && is_blank((*this)[count - 1])) --count;
    return count;
  }

 private:
  std::string_view text_;
  std::vector<std::size_t> starts_;
};

// The header row: its columns in file order, N (or, on general data, d and
// k), and whether it has torques (outputs).
struct Header {
  std::vector<std::pair<Kind, int>> columns;
  std::vector<std::string> names;
  int dof = 0;          // robot layout: N; 0 on general data
  int inputs = 0;       // general data: d, the largest x index
  bool any_tau = false; // tau (general: y) columns present
  int outputs = 0;      // general data: k, the largest y index
  bool general() const { return inputs > 0; }
};

// The smallest index in 1..count that no column of kind `k` has, or 0 when
// all are present; sizes nothing by `count` (a header index may be huge).
int first_missing(const Header& h, Kind k, int count) {
  std::vector<int> present;
  for (const auto& [kind, index] : h.columns) {
    if (kind == k) present.push_back(index);
  }
  std::sort(present.begin(), present.end());
  int expected = 1;
  for (const int index : present) {
    if (index == expected) ++expected;
    if (index > expected) break;
  }
  return expected <= count ? expected : 0;
}

// Every q, qd and qdd column must be present, so a q index beyond a third of
// the columns means some are missing: names the first missing one.
void check_q_index_plausible(const Header& h, const std::string& path) {
  if (static_cast<std::size_t>(h.dof) <= h.columns.size() / 3) return;
  for (const Kind k : {Kind::Q, Kind::Qd, Kind::Qdd}) {
    if (const int missing = first_missing(h, k, h.dof)) {
      throw DataError(path + ":1: missing column '" + kind_prefix(k) + std::to_string(missing) +
                      "' (N = " + std::to_string(h.dof) + " from the q columns)");
    }
  }
}

// General data (SPEC §9): x1..xd each exactly once and, when any y column is
// there, y1..yk each exactly once (d and k the largest indices).
void check_general_columns(Header& h, const std::string& path) {
  for (const auto& [kind, index] : h.columns) {
    int& largest = kind == Kind::X ? h.inputs : h.outputs;
    largest = std::max(largest, index);
  }
  h.any_tau = h.outputs > 0;
  if (h.inputs == 0) throw DataError(path + ":1: no input columns x1..xd in the header (general data: x1..xd,y1..yk)");
  for (const Kind k : {Kind::X, Kind::Y}) {
    const int count = k == Kind::X ? h.inputs : h.outputs;
    if (const int missing = first_missing(h, k, count)) {
      throw DataError(path + ":1: missing column '" + kind_prefix(k) + std::to_string(missing) + "' (" +
                      (k == Kind::X ? "d" : "k") + " = " + std::to_string(count) + " from the " + kind_prefix(k) +
                      " columns)");
    }
  }
  // Every index is now at most the column count: one slot per column name.
  std::vector<bool> seen(2 * h.columns.size() + 2, false);
  for (std::size_t c = 0; c < h.columns.size(); ++c) {
    const auto [kind, index] = h.columns[c];
    const std::size_t slot = 2 * static_cast<std::size_t>(index) + (kind == Kind::Y ? 1 : 0);
    if (seen[slot]) throw DataError(path + ":1: duplicate column '" + h.names[c] + "'");
    seen[slot] = true;
  }
}

// Robot and general columns in one header: names the first column of the minority layout.
void check_one_layout(const Header& h, const std::string& path) {
  const auto general = std::count_if(h.columns.begin(), h.columns.end(), [](const auto& c) { return is_general(c.first); });
  if (general == 0 || general == static_cast<std::ptrdiff_t>(h.columns.size())) return;
  const bool odd_general = 2 * general <= static_cast<std::ptrdiff_t>(h.columns.size());
  std::size_t c = 0;
  while (is_general(h.columns[c].first) != odd_general) ++c;
  throw DataError(path + ":1: column '" + h.names[c] +
                  "' mixes the two layouts: robot data have q1..qN,qd1..qdN,qdd1..qddN[,tau1..tauN], general data "
                  "x1..xd[,y1..yk]");
}

// Each of q1..qN, qd1..qdN, qdd1..qddN (and tau1..tauN if any) exactly once,
// no index beyond N; sets `any_tau`.
void check_columns_complete(Header& h, const std::string& path) {
  // slot[kind][index-1] = column number
  std::vector<std::vector<int>> slot(4, std::vector<int>(static_cast<std::size_t>(h.dof), -1));
  for (std::size_t c = 0; c < h.columns.size(); ++c) {
    const auto [kind, index] = h.columns[c];
    if (index > h.dof) {
      throw DataError(path + ":1: column '" + h.names[c] + "' has no matching 'q" + std::to_string(index) +
                      "' (the header has q1..q" + std::to_string(h.dof) + ")");
    }
    int& s = slot[static_cast<int>(kind)][static_cast<std::size_t>(index - 1)];
    if (s >= 0) throw DataError(path + ":1: duplicate column '" + h.names[c] + "'");
    s = static_cast<int>(c);
  }
  for (int i = 0; i < h.dof; ++i) h.any_tau = h.any_tau || slot[3][static_cast<std::size_t>(i)] >= 0;
  for (int k = 0; k < 4; ++k) {
    if (k == 3 && !h.any_tau) continue;
    for (int i = 0; i < h.dof; ++i) {
      if (slot[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)] < 0) {
        throw DataError(path + ":1: missing column '" + kind_prefix(static_cast<Kind>(k)) + std::to_string(i + 1) +
                        "' (N = " + std::to_string(h.dof) + " from the q columns)");
      }
    }
  }
}

Header parse_header(std::string_view line, const std::string& path) {
  Header h;
  for (std::size_t pos = 0;;) {
    const std::size_t comma = line.find(',', pos);
    std::string_view field = trim(line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos));
    if (field.size() >= 2 && field.front() == '"' && field.back() == '"') field = field.substr(1, field.size() - 2);
    const auto parsed = parse_column_name(field);
    if (!parsed) {
      throw DataError(path + ":1: unknown column '" + echo_input(field) +
                      "' (expected q1..qN, qd1..qdN, qdd1..qddN and optionally tau1..tauN; general data: x1..xd and "
                      "optionally y1..yk)");
    }
    h.columns.push_back(*parsed);
    h.names.emplace_back(field);
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  check_one_layout(h, path);
  if (is_general(h.columns.front().first)) {
    check_general_columns(h, path);
    return h;
  }
  for (const auto& [kind, index] : h.columns) {
    if (kind == Kind::Q) h.dof = std::max(h.dof, index);
  }
  if (h.dof == 0) throw DataError(path + ":1: no joint-position columns q1..qN in the header");
  if (h.dof > kMaxJoints) {
    throw DataError(path + ":1: column 'q" + std::to_string(h.dof) + "': at most N = " + std::to_string(kMaxJoints) +
                    " joints are supported");
  }
  check_q_index_plausible(h, path);
  check_columns_complete(h, path);
  return h;
}

// Where each column's values go: (matrix, column), X = 0 and tau = 1.
std::vector<std::pair<int, Index>> column_destinations(const Header& h) {
  std::vector<std::pair<int, Index>> dest(h.columns.size());
  for (std::size_t c = 0; c < h.columns.size(); ++c) {
    const auto [kind, index] = h.columns[c];
    if (h.general()) {
      dest[c] = {kind == Kind::Y ? 1 : 0, index - 1};
    } else {
      dest[c] = kind == Kind::Tau ? std::pair<int, Index>{1, index - 1}
                                  : std::pair<int, Index>{0, static_cast<Index>(kind) * h.dof + index - 1};
    }
  }
  return dest;
}

// The data rows being parsed into a data set, with what every row needs.
struct RowSink {
  const Header& header;
  const std::vector<std::pair<int, Index>>& dest;
  const std::string& path;
  Dataset& data;
};

// Parses file line `line_no` (1-based) into row r; the row's first error, if any.
std::optional<ParseError> parse_row(std::string_view line, std::size_t line_no, Index r, const RowSink& sink) {
  const std::size_t ncols = sink.header.columns.size();
  const auto error = [&](const std::string& what) {  // built on failure only: this is the hot loop
    return ParseError{line_no, sink.path + ":" + std::to_string(line_no) + ": " + what};
  };
  std::size_t pos = 0;
  std::size_t c = 0;
  for (;; ++c) {
    const std::size_t comma = line.find(',', pos);
    const std::string_view raw = line.substr(pos, comma == std::string_view::npos ? std::string_view::npos : comma - pos);
    if (c >= ncols) return error("too many fields (expected " + std::to_string(ncols) + ")");
    std::string_view field = trim(raw);
    if (!field.empty() && field.front() == '+') field.remove_prefix(1);
    double value = 0.0;
    const auto res = std::from_chars(field.data(), field.data() + field.size(), value);
    if (field.empty() || res.ec != std::errc() || res.ptr != field.data() + field.size()) {
      return error("column '" + sink.header.names[c] + "': " +
                   (field.empty() ? std::string("empty field") : number_error(parse_number(trim(raw), value), trim(raw))));
    }
    if (!std::isfinite(value)) {
      return error("column '" + sink.header.names[c] + "': " + (std::isnan(value) ? "NaN" : "infinite value") +
                   " is not allowed");
    }
    const auto [m, col] = sink.dest[c];
    (m == 0 ? sink.data.X : sink.data.tau)(r, col) = value;
    if (comma == std::string_view::npos) break;
    pos = comma + 1;
  }
  if (c + 1 < ncols) {
    return error("short row: " + std::to_string(c + 1) + " fields, expected " + std::to_string(ncols));
  }
  return std::nullopt;
}

// Parses lines[first + r] for r in [0, n) into row r of `sink.data` in
// parallel, numbering lines[first] as file line `line0` in messages; throws
// the error of the first bad line (in file order, whatever the schedule).
void parse_rows(const Lines& lines, std::size_t first, Index n, std::size_t line0, const RowSink& sink) {
  ParseError first_error;
#pragma omp parallel
  {
    ParseError local;
#pragma omp for schedule(static) nowait
    for (Index r = 0; r < n; ++r) {
      const std::size_t line_no = static_cast<std::size_t>(r) + line0;
      if (line_no >= local.line) continue;  // this thread already failed earlier
      if (auto e = parse_row(lines[static_cast<std::size_t>(r) + first], line_no, r, sink)) local = std::move(*e);
    }
#pragma omp critical(dynkern_csv_error)
    if (local.line < first_error.line) first_error = std::move(local);
  }
  if (first_error.line != SIZE_MAX) throw DataError(first_error.message);
}

// The header of a data set read in `tau_mode` (the torque columns checked).
Header parse_dataset_header(std::string_view line, const std::string& path, TauColumns tau_mode) {
  Header header = parse_header(line, path);
  if (tau_mode == TauColumns::Required && !header.any_tau) {
    throw DataError(path + ":1: " +
                    (header.general() ? std::string("no output columns y1..yk")
                                      : "no torque columns tau1..tau" + std::to_string(header.dof)) +
                    " (this command needs them)");
  }
  return header;
}

// Parses `n` data lines of `lines` from `first` (file line `line0`) under `header`.
Dataset parse_data_lines(const Header& header, const Lines& lines, std::size_t first, Index n, std::size_t line0,
                         const std::string& path) {
  Dataset data;
  data.dof = header.dof;
  data.X.resize(n, header.general() ? header.inputs : 3 * header.dof);
  if (header.any_tau) data.tau.resize(n, header.general() ? header.outputs : header.dof);
  const std::vector<std::pair<int, Index>> dest = column_destinations(header);
  parse_rows(lines, first, n, line0, {header, dest, path, data});
  return data;
}

}  // namespace

Dataset parse_dataset_csv(std::string_view text, std::string_view source, TauColumns tau_mode) {
  const std::string path(source);
  if (text.starts_with("\xEF\xBB\xBF")) text.remove_prefix(3);  // UTF-8 byte-order mark
  if (is_blank(text)) throw detail::empty_dataset_file(path);
  const Lines lines(text);  // the header is line 1
  const std::size_t line_count = lines.without_trailing_blank(1);
  const Header header = parse_dataset_header(lines[0], path, tau_mode);
  if (line_count < 2) throw DataError(path + ": no data rows after the header");
  return parse_data_lines(header, lines, 1, static_cast<Index>(line_count - 1), 2, path);
}

namespace detail {

DataError empty_dataset_file(const std::string& path) {
  return DataError(path + ": empty file (expected a header row q1..qN,qd1..qdN,qdd1..qddN[,tau1..tauN] or, general "
                          "data, x1..xd[,y1..yk])");
}

int open_regular_file(const std::string& path, std::size_t& size) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) throw IoError("cannot read '" + path + "': " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw IoError("cannot read '" + path + "': not a regular file");
  }
  size = static_cast<std::size_t>(st.st_size);
  return fd;
}

std::string csv_header_line(const std::vector<std::string>& header) {
  std::string line;
  for (std::size_t c = 0; c < header.size(); ++c) {
    if (c > 0) line.push_back(',');
    line += header[c];
  }
  line.push_back('\n');
  return line;
}

void append_csv_rows(const MatrixCRef& values, Index r0, Index r1, std::string& out) {
  for (Index r = r0; r < r1; ++r) {
    for (Index c = 0; c < values.cols(); ++c) {
      if (c > 0) out.push_back(',');
      append_number(out, values(r, c));
    }
    out.push_back('\n');
  }
}

CsvLineCount count_csv_lines(std::string_view body) {
  const Lines lines(body);
  return {lines.size(), lines.without_trailing_blank(0)};
}

Dataset parse_dataset_csv_lines(std::string_view header, std::string_view body, std::size_t rows,
                                std::size_t first_line, std::string_view source, TauColumns tau) {
  const std::string path(source);
  if (header.starts_with("\xEF\xBB\xBF")) header.remove_prefix(3);
  if (header.ends_with('\n')) header.remove_suffix(1);
  const Header parsed = parse_dataset_header(header, path, tau);
  const Lines lines(body);
  if (rows > lines.size()) throw_invalid("CSV rows", "at most " + std::to_string(lines.size()), std::to_string(rows));
  return parse_data_lines(parsed, lines, 0, static_cast<Index>(rows), first_line, path);
}

}  // namespace detail

void write_csv(const std::string& path, const std::vector<std::string>& header, const MatrixCRef& values) {
  AtomicOutputFile file(path);
  write_csv(file.stream(), header, values);
  file.commit();
}

void write_csv(std::ostream& out, const std::vector<std::string>& header, const MatrixCRef& values) {
  if (static_cast<Index>(header.size()) != values.cols()) {
    throw_invalid("header", std::to_string(values.cols()) + " names", std::to_string(header.size()));
  }
  out << detail::csv_header_line(header);
  // Rows are formatted in parallel, a batch of chunks at a time, and written in order.
  const Index rows = values.rows();
  const Index chunk = 2048;
  const Index chunks = (rows + chunk - 1) / chunk;
  const Index batch = 64;
  std::vector<std::string> text(static_cast<std::size_t>(std::min(batch, std::max<Index>(chunks, 1))));
  for (Index b0 = 0; b0 < chunks; b0 += batch) {
    const Index b1 = std::min(chunks, b0 + batch);
#pragma omp parallel for schedule(static)
    for (Index b = b0; b < b1; ++b) {
      std::string& s = text[static_cast<std::size_t>(b - b0)];
      s.clear();
      detail::append_csv_rows(values, b * chunk, std::min(rows, (b + 1) * chunk), s);
    }
    for (Index b = b0; b < b1; ++b) out << text[static_cast<std::size_t>(b - b0)];
  }
}

void write_dataset_csv(const std::string& path, const Dataset& data) {
  AtomicOutputFile file(path);
  write_dataset_csv(file.stream(), data);
  file.commit();
}

void write_dataset_csv(std::ostream& out, const Dataset& data) {
  if (data.general()) {
    if (data.has_tau() && data.tau.rows() != data.X.rows()) {
      throw_invalid("Dataset::tau rows", std::to_string(data.X.rows()), std::to_string(data.tau.rows()));
    }
    const auto header = general_header(static_cast<int>(data.X.cols()), static_cast<int>(data.tau.cols()));
    if (!data.has_tau()) {
      write_csv(out, header, data.X);
      return;
    }
    Matrix all(data.X.rows(), data.X.cols() + data.tau.cols());
    all << data.X, data.tau;
    write_csv(out, header, all);
    return;
  }
  if (data.X.cols() != 3 * data.dof) {
    throw_invalid("Dataset::X columns", std::to_string(3 * data.dof), std::to_string(data.X.cols()));
  }
  if (data.has_tau() && (data.tau.rows() != data.X.rows() || data.tau.cols() != data.dof)) {
    throw_invalid("Dataset::tau size", std::to_string(data.X.rows()) + " x " + std::to_string(data.dof),
                  std::to_string(data.tau.rows()) + " x " + std::to_string(data.tau.cols()));
  }
  if (!data.has_tau()) {
    write_csv(out, dataset_header(data.dof, false), data.X);
    return;
  }
  Matrix all(data.X.rows(), 4 * data.dof);
  all << data.X, data.tau;
  write_csv(out, dataset_header(data.dof, true), all);
}

}  // namespace dynkern
