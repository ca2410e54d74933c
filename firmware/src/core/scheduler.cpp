#include "usv/fw/scheduler.hpp"

namespace usv::fw {

void LatenessHistogram::add(std::uint64_t late_us) noexcept {
  std::uint64_t bin;
  if (late_us < kFineBins) {
    bin = late_us;
  } else {
    const std::uint64_t coarse = (late_us - kFineBins) / 100;
    bin = coarse < kCoarseBins ? kFineBins + coarse : kBins - 1;
  }
  ++bins_[bin];
  ++count_;
}

std::uint64_t LatenessHistogram::percentile_us(double p) const noexcept {
  if (count_ == 0) return 0;
  if (p < 0.0) p = 0.0;
  if (p > 1.0) p = 1.0;
  // Smallest bin whose cumulative count reaches ceil(p * count) (at least 1).
  auto rank = static_cast<std::uint64_t>(p * static_cast<double>(count_));
  if (static_cast<double>(rank) < p * static_cast<double>(count_)) ++rank;
  if (rank == 0) rank = 1;
  std::uint64_t cum = 0;
  for (std::uint32_t i = 0; i < kBins; ++i) {
    cum += bins_[i];
    if (cum >= rank) {
      if (i < kFineBins) return i + 1u;
      if (i < kBins - 1) return kFineBins + (static_cast<std::uint64_t>(i - kFineBins) + 1u) * 100u;
      return UINT64_MAX;
    }
  }
  return UINT64_MAX;
}

TickStart TickScheduler::begin(std::uint64_t now_us) noexcept {
  TickStart t;
  std::uint64_t index = next_index_;
  if (now_us > start_us_) {
    const std::uint64_t newest_due = (now_us - start_us_) / period_us_;
    if (newest_due > index) {
      t.skipped = newest_due - index;
      index = newest_due;
    }
  }
  t.index = index;
  t.due_us = start_us_ + index * period_us_;
  t.now_us = now_us;
  t.late_us = now_us > t.due_us ? now_us - t.due_us : 0;
  stats_.skipped_ticks += t.skipped;
  if (t.late_us > stats_.max_late_us) stats_.max_late_us = t.late_us;
  hist_.add(t.late_us);
  current_index_ = index;
  next_index_ = index + 1;
  begin_us_ = now_us;
  ++stats_.ticks;
  return t;
}

bool TickScheduler::end(std::uint64_t now_us) noexcept {
  const std::uint64_t compute = now_us > begin_us_ ? now_us - begin_us_ : 0;
  stats_.last_compute_us = compute;
  if (compute > stats_.max_compute_us) stats_.max_compute_us = compute;
  const std::uint64_t next_due = start_us_ + (current_index_ + 1) * period_us_;
  if (now_us > next_due) {
    ++stats_.overruns;
    return true;
  }
  return false;
}

}  // namespace usv::fw
