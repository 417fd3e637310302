// Reassembles complete scans (all regions, every sample) from the error-chunk stream.
// Header-only, no middleware: used by `designer serve` and `monitor`.
//
// Chunks arrive in order per writer (RELIABLE). A scan is complete when every region
// 1..regions_in_scan has all its region_samples. A sequence gap, a chunk that does not
// continue its region, or a scan joined mid-way marks that scan broken: it is dropped (and
// counted), never handed out partially. A sequence number going backwards means the twin
// restarted: partial scans are dropped and counting starts again.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "idl/messages.h"
#include "twin/scan_record.h"

namespace scantwin::net {

struct CompletedScan {
  std::uint32_t scan_id = 0;
  std::uint32_t design_id = 0;  // filter set active during the scan (0 = none)
  ScanRecord record;            // regions in order 1..R, t_s = i * sample_period (s, region-relative)
  std::uint64_t samples() const {
    std::uint64_t n = 0;
    for (const auto& r : record.regions) n += r.samples();
    return n;
  }
};

class ScanAssembler {
 public:
  // Feeds one chunk; returns the scan this chunk completed, if any.
  std::optional<CompletedScan> add(const ErrorChunkMsg& c) {
    ++chunks_;
    if (have_seq_ && c.sequence_number < next_seq_) {  // writer restarted
      ++restarts_;
      dropped_ += partial_.size();
      partial_.clear();
    } else if (have_seq_ && c.sequence_number > next_seq_) {
      gaps_ += c.sequence_number - next_seq_;
      for (auto& p : partial_) p.second.broken = true;
    }
    have_seq_ = true;
    next_seq_ = c.sequence_number + 1;

    auto it = partial_.find(c.scan_id);
    if (it == partial_.end()) {
      // Older partial scans can no longer complete (the twin scans one scan at a time).
      for (auto p = partial_.begin(); p != partial_.end();) {
        if (p->first < c.scan_id) {
          ++dropped_;
          p = partial_.erase(p);
        } else {
          ++p;
        }
      }
      Partial np;
      np.design_id = c.design_id;
      np.regions.resize(c.regions_in_scan);
      np.broken = !(c.region == 1 && c.first_sample == 0) || c.regions_in_scan == 0;
      it = partial_.emplace(c.scan_id, std::move(np)).first;
    }
    Partial& p = it->second;
    if (!p.broken) p.broken = !append(p, c);
    if (p.broken) return std::nullopt;
    if (!complete(p)) return std::nullopt;
    CompletedScan out;
    out.scan_id = c.scan_id;
    out.design_id = p.design_id;
    out.record.regions = std::move(p.regions);
    for (auto& r : out.record.regions) {
      r.t_s.resize(static_cast<std::size_t>(r.error.cols()));
      for (std::size_t i = 0; i < r.t_s.size(); ++i) r.t_s[i] = static_cast<double>(i) * r.sample_period_s;
    }
    partial_.erase(it);
    ++completed_;
    return out;
  }

  std::uint64_t chunks() const { return chunks_; }
  std::uint64_t sequence_gaps() const { return gaps_; }  // chunks missing in the stream
  std::uint64_t dropped_scans() const { return dropped_; }
  std::uint64_t completed_scans() const { return completed_; }
  std::uint64_t writer_restarts() const { return restarts_; }

 private:
  struct Partial {
    std::uint32_t design_id = 0;
    std::vector<RegionRecord> regions;  // index region - 1
    std::vector<std::uint64_t> filled;
    bool broken = false;
  };

  static bool append(Partial& p, const ErrorChunkMsg& c) {
    if (c.region < 1 || c.region > p.regions.size() || c.design_id != p.design_id) return false;
    if (c.samples.size() % kNumAxes != 0 || c.region_samples == 0) return false;
    if (p.filled.size() != p.regions.size()) p.filled.assign(p.regions.size(), 0);
    RegionRecord& r = p.regions[c.region - 1];
    std::uint64_t& filled = p.filled[c.region - 1];
    if (filled == 0 && r.error.cols() == 0) {
      if (c.first_sample != 0) return false;
      r.region = static_cast<int>(c.region);
      r.sample_period_s = c.sample_period_s;
      r.error.resize(kNumAxes, c.region_samples);
    }
    const std::size_t n = c.num_samples();
    if (c.first_sample != filled || filled + n > static_cast<std::uint64_t>(r.error.cols()) ||
        c.sample_period_s != r.sample_period_s)
      return false;
    for (std::size_t i = 0; i < n; ++i)
      for (int a = 0; a < kNumAxes; ++a) r.error(a, static_cast<Eigen::Index>(filled + i)) = c.samples[kNumAxes * i + a];
    filled += n;
    return true;
  }
  static bool complete(const Partial& p) {
    if (p.filled.size() != p.regions.size()) return false;
    for (std::size_t i = 0; i < p.regions.size(); ++i)
      if (p.regions[i].error.cols() == 0 || p.filled[i] != static_cast<std::uint64_t>(p.regions[i].error.cols()))
        return false;
    return true;
  }

  std::map<std::uint32_t, Partial> partial_;
  bool have_seq_ = false;
  std::uint64_t next_seq_ = 0;
  std::uint64_t chunks_ = 0, gaps_ = 0, dropped_ = 0, completed_ = 0, restarts_ = 0;
};

// Splits one scan into chunks of at most `chunk_samples` samples (the twin's side).
// sequence numbers continue from `next_sequence` (updated).
inline std::vector<ErrorChunkMsg> split_into_chunks(const ScanRecord& scan, std::uint32_t scan_id,
                                                    std::uint32_t design_id, std::size_t chunk_samples,
                                                    std::uint64_t& next_sequence) {
  if (chunk_samples == 0 || chunk_samples > kMaxChunkSamples)
    throw std::invalid_argument("chunk size must be 1.." + std::to_string(kMaxChunkSamples) + " samples");
  std::vector<ErrorChunkMsg> out;
  const auto R = static_cast<std::uint32_t>(scan.regions.size());
  for (std::uint32_t ri = 0; ri < R; ++ri) {
    const RegionRecord& r = scan.regions[ri];
    const auto n = static_cast<std::size_t>(r.error.cols());
    for (std::size_t first = 0; first < n; first += chunk_samples) {
      const std::size_t m = std::min(chunk_samples, n - first);
      ErrorChunkMsg c;
      c.sequence_number = next_sequence++;
      c.scan_id = scan_id;
      c.region = ri + 1;
      c.regions_in_scan = R;
      c.first_sample = first;
      c.region_samples = static_cast<std::uint32_t>(n);
      c.sample_period_s = r.sample_period_s;
      c.design_id = design_id;
      c.samples.resize(kNumAxes * m);
      for (std::size_t i = 0; i < m; ++i)
        for (int a = 0; a < kNumAxes; ++a)
          c.samples[kNumAxes * i + a] = r.error(a, static_cast<Eigen::Index>(first + i));
      out.push_back(std::move(c));
    }
  }
  return out;
}

}  // namespace scantwin::net
