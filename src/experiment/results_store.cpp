#include "experiment/results_store.hpp"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

#include "dynkern/core/error.hpp"
#include "dynkern/io/atomic_file.hpp"

namespace dynkern {

namespace {

using experiment_detail::exact_number;

std::string join(const std::vector<double>& v) {
  std::string s;
  // Exact: a resumed run inherits σ from these.
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ";" : "") + exact_number(v[i]);
  return s;
}

std::vector<double> split_numbers(const std::string& s) {
  std::vector<double> v;
  if (s.empty()) return v;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ';')) v.push_back(std::stod(item));
  return v;
}

std::string header_line() {
  std::string line;
  for (const auto& c : result_columns()) line += (line.empty() ? "" : ",") + c;
  return line;
}

// One data line of results.csv; throws std::exception (std::stod, parse_*) when malformed.
ResultRow parse_row(const std::vector<std::string>& f) {
  ResultRow r;
  r.condition = parse_condition(f[0]);
  r.dof = std::stoi(f[1]);
  r.robot = std::stoi(f[2]);
  r.kernel = parse_kernel_type(f[3]);
  r.variant = parse_variant(f[4]);
  r.rms = std::stod(f[5]);
  r.pe = std::stod(f[6]);
  r.rms_clean = std::stod(f[7]);
  r.pe_clean = std::stod(f[8]);
  r.sigma = split_numbers(f[9]);
  r.sigma_rbfs = split_numbers(f[10]);
  r.delta = split_numbers(f[11]);
  r.lambda = split_numbers(f[12]);
  r.fit_seconds = std::stod(f[13]);
  r.predict_us_per_sample = std::stod(f[14]);
  return r;
}

}  // namespace

std::vector<ResultRow> read_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw IoError("cannot read '" + path + "'");
  std::string line;
  std::getline(in, line);
  if (line != header_line()) throw DataError(path + ":1: not a dynkern results file (unexpected header)");
  const std::size_t columns = result_columns().size();
  std::vector<ResultRow> rows;
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    std::vector<std::string> f;
    std::stringstream s(line);
    std::string item;
    while (std::getline(s, item, ',')) f.push_back(item);
    if (line.back() == ',') f.emplace_back();
    if (f.size() != columns) {
      throw DataError(path + ":" + std::to_string(line_no) + ": expected " + std::to_string(columns) + " fields, got " +
                      std::to_string(f.size()));
    }
    try {
      rows.push_back(parse_row(f));
    } catch (const std::exception& e) {
      throw DataError(path + ":" + std::to_string(line_no) + ": malformed row (" + e.what() + ")");
    }
  }
  return rows;
}

namespace experiment_detail {

std::string exact_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.17g", v);
  return buffer;
}

RowKey row_key(Condition condition, int dof, int robot, KernelType kernel, KernelVariant variant) {
  return {static_cast<int>(condition), dof, robot, static_cast<int>(kernel), static_cast<int>(variant)};
}

RowKey key_of(const ResultRow& r) { return row_key(r.condition, r.dof, r.robot, r.kernel, r.variant); }

void write_results(const std::vector<ResultRow>& rows, const std::string& path) {
  AtomicOutputFile file(path);
  auto& out = file.stream();
  out << header_line() << '\n';
  for (const ResultRow& r : rows) {
    out << to_string(r.condition) << ',' << r.dof << ',' << r.robot << ',' << to_string(r.kernel) << ','
        << to_string(r.variant);
    for (double v : {r.rms, r.pe, r.rms_clean, r.pe_clean}) out << ',' << exact_number(v);
    for (const auto* list : {&r.sigma, &r.sigma_rbfs, &r.delta, &r.lambda}) out << ',' << join(*list);
    out << ',' << exact_number(r.fit_seconds) << ',' << exact_number(r.predict_us_per_sample) << '\n';
  }
  file.commit();
}

ResultsStore::ResultsStore(const std::string& identity, const std::string& out_dir, bool writer)
    : results_path_(out_dir + "/results.csv"), writer_(writer) {
  if (writer_) std::filesystem::create_directories(out_dir);
  const std::string config_path = out_dir + "/config.json";
  if (std::filesystem::exists(results_path_)) {
    std::ifstream in(config_path);
    std::string previous((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    while (!previous.empty() && previous.back() == '\n') previous.pop_back();
    if (previous != identity) {
      throw InvalidArgument(out_dir + " holds results of another configuration (" + config_path +
                            "): choose another --out directory or remove it");
    }
    rows_ = read_results(results_path_);
  } else if (writer_) {
    AtomicOutputFile file(config_path);
    file.stream() << identity << '\n';
    file.commit();
  }
  for (const ResultRow& r : rows_) keys_.insert(key_of(r));
}

bool ResultsStore::has(const RowKey& key) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return keys_.count(key) > 0;
}

std::vector<ResultRow> ResultsStore::find(const RowKey& key) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  std::vector<ResultRow> found;
  for (const ResultRow& r : rows_) {
    if (key_of(r) == key) found.push_back(r);
  }
  return found;
}

void ResultsStore::add(std::vector<ResultRow> rows) {
  const std::lock_guard<std::mutex> lock(mutex_);
  for (ResultRow& row : rows) {
    keys_.insert(key_of(row));
    added_.push_back(row);
    rows_.push_back(std::move(row));
  }
  write_locked();
}

std::vector<ResultRow> ResultsStore::added() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  return added_;
}

std::vector<ResultRow> ResultsStore::finish() {
  const std::lock_guard<std::mutex> lock(mutex_);
  write_locked();
  return rows_;
}

void ResultsStore::write_locked() {
  std::sort(rows_.begin(), rows_.end(), [](const ResultRow& a, const ResultRow& b) { return key_of(a) < key_of(b); });
  if (writer_) write_results(rows_, results_path_);
}

}  // namespace experiment_detail
}  // namespace dynkern
