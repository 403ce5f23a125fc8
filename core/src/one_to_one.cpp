#include "detail/one_to_one.hpp"

#include <algorithm>

#include "detail/assignment.hpp"

namespace semvtr::detail {

namespace {}  // namespace

// The taught objects of class `cls`, grown, into m.cols / m.grown_cols / m.area_cols.
void taught_of_class(const Scene& taught, int cls, float alpha, OneToOne& m) {
  m.cols.clear(), m.grown_cols.clear(), m.area_cols.clear();
  for (int k = 0; k < static_cast<int>(taught.objects.size()); ++k) {
    const auto& o = taught.objects[static_cast<std::size_t>(k)];
    if (o.class_id != cls) continue;
    m.cols.push_back(k), m.grown_cols.push_back(o.box.scaled(alpha));
    m.area_cols.push_back(m.grown_cols.back().area());
  }
}

namespace {

// The group's weights against m.cols into m.weights, row-major.
void weigh(int b, int e, OneToOne& m) {
  const std::size_t cols = m.cols.size();
  m.weights.resize(static_cast<std::size_t>(e - b) * cols);
  for (int i = b; i < e; ++i) {
    const auto r = static_cast<std::size_t>(m.group_rows[static_cast<std::size_t>(i)]);
    for (std::size_t j = 0; j < cols; ++j)
      m.weights[static_cast<std::size_t>(i - b) * cols + j] =
          grown_dice(m.grown[r], m.area[r], m.grown_cols[j], m.area_cols[j]);
  }
}

}  // namespace

// A single current object takes its best taught one, several share them optimally.
void match_group(std::size_t g, OneToOne& m) {
  const int b = m.group_start[g], e = m.group_start[g + 1];
  const int rows = e - b, cols = static_cast<int>(m.cols.size());
  if (cols == 0) return;
  weigh(b, e, m);
  m.result.assign(static_cast<std::size_t>(rows), -1);
  if (rows == 1) {
    float best = 0;
    for (int j = 0; j < cols; ++j)
      if (m.weights[static_cast<std::size_t>(j)] > best) best = m.weights[static_cast<std::size_t>(j)], m.result[0] = j;
  } else {
    max_weight_assignment(m.weights.data(), rows, cols, m.result.data());
  }
  for (int i = 0; i < rows; ++i) {
    const int j = m.result[static_cast<std::size_t>(i)];
    if (j < 0) continue;
    const auto r = static_cast<std::size_t>(m.group_rows[static_cast<std::size_t>(b + i)]);
    m.taught[r] = m.cols[static_cast<std::size_t>(j)];
    m.score[r] = m.weights[static_cast<std::size_t>(i * cols + j)];
  }
}

float matched_score(int current_count, int taught_count, const OneToOne& m) {
  float sum = 0;
  for (int r = 0; r < current_count; ++r)
    if (m.taught[static_cast<std::size_t>(r)] >= 0) sum += m.score[static_cast<std::size_t>(r)];
  return sum / static_cast<float>(std::max(current_count, taught_count));
}

void prepare(const Scene& current, float alpha, OneToOne& m) {
  const int rows = static_cast<int>(current.objects.size());
  m.grown.clear(), m.area.clear(), m.group_class.clear(), m.group_rows.clear(), m.group_start.clear();
  for (const auto& o : current.objects) m.grown.push_back(o.box.scaled(alpha)), m.area.push_back(m.grown.back().area());
  for (int r = 0; r < rows; ++r) {
    const int cls = current.objects[static_cast<std::size_t>(r)].class_id;
    if (std::find(m.group_class.begin(), m.group_class.end(), cls) != m.group_class.end()) continue;
    m.group_class.push_back(cls);
    m.group_start.push_back(static_cast<int>(m.group_rows.size()));
    for (int q = r; q < rows; ++q)
      if (current.objects[static_cast<std::size_t>(q)].class_id == cls) m.group_rows.push_back(q);
  }
  m.group_start.push_back(static_cast<int>(m.group_rows.size()));
}

float match_one_to_one(const Scene& current, const Scene& taught, float alpha, OneToOne& m) {
  prepare(current, alpha, m);
  const auto columns_of = [&](std::size_t g, OneToOne& mm) { taught_of_class(taught, mm.group_class[g], alpha, mm); };
  return match_grouped(static_cast<int>(current.objects.size()), static_cast<int>(taught.objects.size()), columns_of,
                       m);
}

}  // namespace semvtr::detail
