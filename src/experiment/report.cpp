// The experiment's report: summary.csv and summary.md from the result rows.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <string>
#include <tuple>
#include <vector>

#include "dynkern/core/metrics.hpp"
#include "dynkern/experiment/experiment.hpp"
#include "dynkern/io/atomic_file.hpp"
#include "experiment/results_store.hpp"

namespace dynkern {

namespace {

using experiment_detail::exact_number;

struct Stats {
  double mean = 0, sd = 0, min = 0, max = 0;
};

Stats stats_of(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  s.min = *std::min_element(v.begin(), v.end());
  s.max = *std::max_element(v.begin(), v.end());
  for (double x : v) s.mean += x;
  s.mean /= static_cast<double>(v.size());
  for (double x : v) s.sd += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(s.sd / static_cast<double>(v.size() - 1)) : 0.0;
  return s;
}

// The rows of one (condition, variant, kernel, dof), the robots of a table cell.
using GroupKey = std::tuple<int, int, int, int>;
using Groups = std::map<GroupKey, std::vector<const ResultRow*>>;

Groups group_rows(const std::vector<ResultRow>& rows) {
  Groups groups;
  for (const ResultRow& r : rows) {
    groups[{static_cast<int>(r.condition), static_cast<int>(r.variant), static_cast<int>(r.kernel), r.dof}].push_back(&r);
  }
  return groups;
}

// The four error measures of a row: rms, pe, rms_clean, pe_clean.
constexpr int kMeasures = 4;
double measure(const ResultRow& r, int m) { return m == 0 ? r.rms : m == 1 ? r.pe : m == 2 ? r.rms_clean : r.pe_clean; }

std::vector<double> values_of(const std::vector<const ResultRow*>& rows, int m) {
  std::vector<double> v;
  for (const ResultRow* r : rows) v.push_back(measure(*r, m));
  return v;
}

// summary.csv: per group, mean, sd, min, max and dB of every measure, and the mean times.
void write_summary_csv(const Groups& groups, const std::string& path) {
  AtomicOutputFile file(path);
  auto& out = file.stream();
  out << "condition,variant,kernel,dof,robots";
  for (const char* m : {"rms", "pe", "rms_clean", "pe_clean"}) {
    out << ',' << m << "_mean," << m << "_sd," << m << "_min," << m << "_max," << m << "_db";
  }
  out << ",fit_seconds_mean,predict_us_per_sample_mean\n";
  for (const auto& [g, rs] : groups) {
    out << to_string(static_cast<Condition>(std::get<0>(g))) << ',' << to_string(static_cast<KernelVariant>(std::get<1>(g)))
        << ',' << to_string(static_cast<KernelType>(std::get<2>(g))) << ',' << std::get<3>(g) << ',' << rs.size();
    for (int m = 0; m < kMeasures; ++m) {
      const Stats s = stats_of(values_of(rs, m));
      for (double v : {s.mean, s.sd, s.min, s.max, to_db(s.mean)}) out << ',' << exact_number(v);
    }
    std::vector<double> fit, pred;
    for (const ResultRow* r : rs) {
      fit.push_back(r->fit_seconds);
      pred.push_back(r->predict_us_per_sample);
    }
    out << ',' << exact_number(stats_of(fit).mean) << ',' << exact_number(stats_of(pred).mean) << '\n';
  }
  file.commit();
}

// The distinct values of the key's fields present in the groups: the tables' rows and columns.
struct Axes {
  std::vector<int> conditions, variants, kernels, dofs;
};

Axes axes_of(const Groups& groups) {
  Axes a;
  auto add = [](std::vector<int>& v, int x) {
    if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
  };
  for (const auto& [g, rs] : groups) {
    add(a.conditions, std::get<0>(g));
    add(a.variants, std::get<1>(g));
    add(a.kernels, std::get<2>(g));
    add(a.dofs, std::get<3>(g));
  }
  std::sort(a.dofs.begin(), a.dofs.end());
  std::sort(a.kernels.begin(), a.kernels.end());
  std::sort(a.variants.begin(), a.variants.end());
  return a;
}

// One summary.md table: measure m of condition c, a DOF × (variant, kernel) grid of means over robots.
void write_table(std::ostream& md, const Groups& groups, const Axes& a, int c, int m) {
  static const char* const names[kMeasures] = {"RMS", "PE", "RMS vs noise-free targets", "PE vs noise-free targets"};
  md << "\n## " << to_string(static_cast<Condition>(c)) << ": " << names[m] << "\n\n| N |";
  for (int v : a.variants) {
    for (int k : a.kernels) {
      md << ' ' << to_string(static_cast<KernelType>(k));
      if (a.variants.size() > 1) md << " (" << to_string(static_cast<KernelVariant>(v)) << ")";
      md << " |";
    }
  }
  md << "\n|---|";
  for (std::size_t i = 0; i < a.variants.size() * a.kernels.size(); ++i) md << "---|";
  md << '\n';
  for (int d : a.dofs) {
    md << "| " << d << " |";
    for (int v : a.variants) {
      for (int k : a.kernels) {
        const auto it = groups.find({c, v, k, d});
        if (it == groups.end()) {
          md << " – |";
          continue;
        }
        const double mean = stats_of(values_of(it->second, m)).mean;
        char cell[64];
        std::snprintf(cell, sizeof cell, " %.3g (%.1f dB) |", mean, to_db(mean));
        md << cell;
      }
    }
    md << '\n';
  }
}

// summary.md: per condition and measure, a table of the paper's figures.
void write_summary_md(const Groups& groups, const std::string& path) {
  AtomicOutputFile file(path);
  auto& md = file.stream();
  md << "# dynkern experiment summary\n\nMean over robots; dB = 20·log10(mean). Generated by `dynkern experiment`.\n";
  const Axes a = axes_of(groups);
  for (int c : a.conditions) {
    for (int m = 0; m < kMeasures; ++m) {
      if (m >= 2 && c == static_cast<int>(Condition::Ideal)) continue;  // identical to the first two
      write_table(md, groups, a, c, m);
    }
  }
  file.commit();
}

}  // namespace

void write_summaries(const std::vector<ResultRow>& rows, const std::string& out_dir) {
  const Groups groups = group_rows(rows);
  write_summary_csv(groups, out_dir + "/summary.csv");
  write_summary_md(groups, out_dir + "/summary.md");
}

}  // namespace dynkern
