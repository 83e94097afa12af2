#include "splitloop/node/run_record.hpp"

#include <limits>

#include "splitloop/dynamics/units.hpp"

namespace splitloop::node {
namespace {

void append(std::vector<double>& dst, const Vec& v) noexcept {
  for (int i = 0; i < v.size(); ++i) dst.push_back(v[i]);
}

}  // namespace

RunRecorder::RunRecorder(RunRecord& record, const dynamics::Model& model, std::size_t rows,
                         std::size_t periods)
    : rec_(record), nan_(Vec::Constant(model.nv(), std::numeric_limits<double>::quiet_NaN())) {
  RunLog& log = rec_.log;
  const int n = model.nv();
  log.n = n;
  log.types = dynamics::joint_types(model);
  const std::size_t cells = rows * static_cast<std::size_t>(n);
  log.t.reserve(rows);
  for (auto* v : {&log.qd, &log.q, &log.qm, &log.u, &log.tau, &log.s, &log.y}) v->reserve(cells);
  log.age_ms.reserve(rows);
  rec_.tick_age_ms.reserve(periods);
  rec_.events.reserve(256);
}

void RunRecorder::rc_period(TimeNs t, const RcTick& tick) noexcept {
  last_age_ms_ = tick.command_age >= 0 ? static_cast<double>(tick.command_age) * 1e-6 : -1.0;
  if (tick.command_age >= 0 && rec_.tick_age_ms.size() < rec_.tick_age_ms.capacity())
    rec_.tick_age_ms.push_back(last_age_ms_);
  // an exit carries the reason it ended; a safe state whose reason became a
  // latched one (a limit tripped while holding) is recorded again
  if (tick.safe != was_safe_ ||
      (tick.safe && tick.reason != last_reason_ && latched(tick.reason))) {
    if (rec_.events.size() < rec_.events.capacity())
      rec_.events.push_back({t, tick.safe, tick.safe ? tick.reason : last_reason_,
                             tick.safe ? tick.trip_joint : -1, tick.safe ? tick.trip_value : 0.0});
    else
      ++rec_.dropped_events;
  }
  if (tick.safe && (!was_safe_ || latched(tick.reason))) last_reason_ = tick.reason;
  was_safe_ = tick.safe;
}

void RunRecorder::row(TimeNs t, const Row& r) noexcept {
  RunLog& log = rec_.log;
  if (log.t.size() >= log.t.capacity()) {
    ++rec_.dropped_rows;
    return;
  }
  const auto known = [&](const Vec* v) -> const Vec& {
    return v && v->size() == nan_.size() ? *v : nan_;
  };
  log.t.push_back(to_seconds(t));
  append(log.qd, r.qd);
  append(log.q, r.q);
  append(log.qm, known(r.qm));
  append(log.u, r.u);
  append(log.tau, known(r.tau));
  append(log.s, r.law ? r.law->law().sliding() : nan_);
  append(log.y, known(r.y));
  log.age_ms.push_back(last_age_ms_);
}

void RunRecorder::finish(const RcNode& rc, const McNode* mc,
                         const plant::PlantCounters* plant) noexcept {
  rec_.rc = rc.counters();
  rec_.safety = rc.safety();
  if (rc.replica_count() > 1)
    rec_.replicas.assign(rc.replicas().begin(), rc.replicas().begin() + rc.replica_count());
  if (mc) rec_.mc = mc->counters();
  if (plant) rec_.plant = *plant;
}

}  // namespace splitloop::node
