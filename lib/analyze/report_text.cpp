#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "report_output.h"

namespace edgep4 {

namespace {

struct DurationUnit {
  double ns;
  int decimals;
  const char* name;
};
constexpr DurationUnit kDurationUnits[] = {{1, 0, "ns"}, {1e3, 2, "µs"}, {1e6, 3, "ms"}, {1e9, 3, "s"}};

std::size_t integer_digits(const std::string& number) {
  std::size_t n = 0;
  for (char c : number) {
    if (c == '.') break;
    n += c >= '0' && c <= '9';
  }
  return n;
}

}  // namespace

// The unit is chosen by the value as printed, not as measured: 999.9995 ms rounds to
// "1000.000" in ms, and is "1.000 s", as a neighbouring 1 000 000 000 ns is.
std::string format_duration_ns(double ns) {
  for (const DurationUnit& unit : kDurationUnits) {
    const std::string digits = fmt::format("{:.{}f}", ns / unit.ns, unit.decimals);
    if (integer_digits(digits) <= 3 || &unit == &std::end(kDurationUnits)[-1]) return digits + " " + unit.name;
  }
  return {};
}

std::string file_name(const std::string& path) {
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

std::string fsr_cells_origin(const AnalysisReport& rep) {
  return rep.fsr_cells_from == "frames" ? " (from the frames' payload length)" : "";
}

std::string sender_period_note(const AnalysisReport& rep, const StreamReport& s) {
  const std::string own = format_duration_ns(s.sender_period_ns.value_or(0));
  return fmt::format("{} {}:{} -> {}:{}: its SIDs advance every {}, not every nominal {}: its jitter takes SID x {}",
                     file_name(rep.captures[s.capture].file), format_ipv4(s.src_ip),
                     s.src_port, format_ipv4(s.dst_ip), s.dst_port, own,
                     format_duration_ns(static_cast<double>(rep.nominal_period_ns)), own);
}

std::string undecodable_reasons(const CaptureReport& c) {
  std::string reasons;
  const auto add = [&reasons](std::string_view what, std::uint64_t count, std::string_view note = "") {
    if (count) reasons += fmt::format("{}{} {}{}", reasons.empty() ? "" : ", ", what, count, note);
  };
  for (std::size_t i = 1; i < kFrameStatusCount; ++i)
    add(frame_status_name(static_cast<FrameStatus>(i)), c.undecodable[i]);
  add("unknown telemetry version", c.unknown_telemetry_version, " (decoded, no residence)");
  add("implausible residence", c.implausible_residence, " (decoded, no residence)");
  return reasons;
}

namespace {

// `align` has one letter per column: 'l' for names, 'r' for numbers (missing letters mean 'r').
class TextTable {
 public:
  TextTable(std::vector<std::string> header, std::string align) : align_(std::move(align)) {
    rows_.push_back(std::move(header));
  }
  void add(std::vector<std::string> row) { rows_.push_back(std::move(row)); }
  std::string render(const std::string& indent = "  ") const {
    std::vector<std::size_t> width;
    for (const auto& r : rows_) {
      if (width.size() < r.size()) width.resize(r.size(), 0);
      for (std::size_t i = 0; i < r.size(); ++i) width[i] = std::max(width[i], display_width(r[i]));
    }
    std::string out;
    for (const auto& r : rows_) {
      std::string line = indent;
      for (std::size_t i = 0; i < r.size(); ++i) {
        const std::size_t pad = width[i] - display_width(r[i]);
        if (i > 0) line += "  ";
        if (i < align_.size() && align_[i] == 'l') line += r[i] + std::string(i + 1 == r.size() ? 0 : pad, ' ');
        else line += std::string(pad, ' ') + r[i];
      }
      out += line + "\n";
    }
    return out;
  }

 private:
  static std::size_t display_width(const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;  // count UTF-8 code points
    return n;
  }
  std::vector<std::vector<std::string>> rows_;
  std::string align_;
};

std::vector<std::string> distribution_cells(const DistributionSummary& d) {
  if (d.count == 0) return {"0", "-", "-", "-", "-", "-", "-", "-", "-"};
  auto t = [](std::uint64_t v) { return format_duration_ns(static_cast<double>(v)); };
  return {fmt::format("{}", d.count), t(d.min), t(d.p50), t(d.p90), t(d.p99), t(d.p99_9), t(d.max),
          format_duration_ns(d.mean), format_duration_ns(d.stddev)};
}

std::vector<std::string> with(std::vector<std::string> head, const std::vector<std::string>& tail) {
  head.insert(head.end(), tail.begin(), tail.end());
  return head;
}

const std::vector<std::string> kDistributionHeader{"count", "min", "p50", "p90", "p99", "p99.9", "max", "mean", "stddev"};

}  // namespace

std::string render_analysis_text(const AnalysisReport& rep) {
  std::string out;
  std::string ports;
  for (auto p : rep.udp_ports) ports += (ports.empty() ? "" : ", ") + std::to_string(p);
  out += fmt::format("edgep4 analyze {}: config {}, UDP destination ports {}, {} FSR cells{}\n", rep.version,
                     rep.config_source, ports, rep.fsr_cells, fsr_cells_origin(rep));
  out += fmt::format("Percentiles: nearest rank; exact below {} ns, otherwise at most {:.2f} % below the true value\n",
                     LogLinearHistogram::kExactBelow, rep.relative_error_bound * 100);

  out += "\nCaptures\n";
  TextTable caps({"file", "role", "frames", "decoded", "telemetry", "span", "clock"}, "llrrrrl");
  for (const auto& c : rep.captures) {
    caps.add({file_name(c.file), c.role, fmt::format("{}", c.frames), fmt::format("{}", c.decoded),
              fmt::format("{}", c.with_telemetry),
              format_duration_ns(static_cast<double>(c.frames ? c.last_ns - c.first_ns : 0)), c.clock});
  }
  out += caps.render();

  std::string bad;
  for (const auto& c : rep.captures) {
    const std::string reasons = undecodable_reasons(c);
    if (!reasons.empty()) bad += fmt::format("  {}: {} (frames)\n", file_name(c.file), reasons);
  }
  if (!bad.empty()) out += "\nFrames not decoded or not timed, by reason\n" + bad;

  if (rep.decoded_frames == 0) {
    out += "\nNo EdgeP4 frames matched (UDP destination ports " + ports +
           "); nothing to report. Check --config udp_ports and fsr_cells.\n";
    return out;
  }

  out += "\nSwitch residence time (egress_ts - ingress_ts), by traffic class\n";
  if (rep.residence_by_class.empty()) {
    out += "  no frame carried a usable telemetry header\n";
  } else {
    TextTable t(with({"class"}, kDistributionHeader), "l");
    for (const auto& g : rep.residence_by_class)
      t.add(with({std::string(traffic_class_name(g.traffic_class))}, distribution_cells(g.residence_ns)));
    out += t.render();
    out += "\nSwitch residence time, by port pair (telemetry ingress_port -> egress_port)\n";
    TextTable p(with({"ports"}, kDistributionHeader), "l");
    for (const auto& g : rep.residence_by_port_pair)
      p.add(with({fmt::format("{} -> {}", g.ingress_port, g.egress_port)}, distribution_cells(g.residence_ns)));
    out += p.render();
    if (rep.port_pairs_not_tracked)
      out += fmt::format("  ({} residences on further port pairs not broken out)\n", rep.port_pairs_not_tracked);
  }

  const LoopReport& l = rep.loop;
  if (l.feedback || l.corrections) {
    out += "\nPose-correction loop at the robot host (feedback sent -> correction received, same SID)\n";
    out += fmt::format("  feedback frames {}, corrections {}, matched {}, corrections without feedback {}\n",
                       l.feedback, l.corrections, l.matched, l.corrections_without_feedback);
    TextTable t(with({""}, kDistributionHeader), "l");
    t.add(with({"delay"}, distribution_cells(l.delay_ns)));
    out += t.render();
  }

  if (!rep.tremor.empty()) {
    out += "\nTremor suppression (operator commands)\n";
    TextTable t({"capture", "seen", "discarded", "counted by", "duration", "frame", "rate", "reduction", "drawing length"},
                "lrrl");
    for (const auto& tr : rep.tremor) {
      const std::string name = file_name(rep.captures[tr.capture].file);
      t.add({name, fmt::format("{}", tr.seen), fmt::format("{}", tr.discarded),
             tr.has_before ? "before/after" : "SID gaps", fmt::format("{:.3f} s", tr.duration_s),
             fmt::format("{:.0f} B", tr.frame_bytes), fmt::format("{:.1f} kbps", tr.rate_kbps),
             fmt::format("{:.2f} %", tr.reduction_pct), fmt::format("{:.1f} mm", tr.drawing_length_mm)});
      if (tr.has_before) {
        t.add({file_name(rep.captures[tr.before_capture].file) + " (before)", fmt::format("{}", tr.before_seen), "0",
               "-", fmt::format("{:.3f} s", tr.duration_s), "", fmt::format("{:.1f} kbps", tr.before_rate_kbps), "",
               fmt::format("{:.1f} mm", tr.before_drawing_length_mm)});
      }
    }
    out += t.render();
    for (const auto& tr : rep.tremor) {
      if (tr.has_before && tr.discarded_sid_gaps != tr.discarded_exact)
        out += fmt::format("  {}: SID gaps alone would count {} discarded (drops after the last frame that passed "
                           "are invisible to them)\n",
                           file_name(rep.captures[tr.capture].file), tr.discarded_sid_gaps);
      if (tr.after_not_in_before)
        out += fmt::format("  {}: {} operator commands have no partner in the before capture\n",
                           file_name(rep.captures[tr.capture].file), tr.after_not_in_before);
    }
    out += "  frame = mean on-wire size (captured length + 4 B FCS); rate = on-wire bytes x 8 / duration;\n"
           "  duration = SIDs sent x nominal period " +
           format_duration_ns(static_cast<double>(rep.nominal_period_ns)) + "\n";
  }

  out += "\nStream health (per capture, class and UDP flow)\n";
  TextTable s({"capture", "class", "flow", "frames", "missing", "loss", "dup", "reordered", "delta p50", "delta p99",
               "delta max", "jitter"},
              "lll");
  for (const auto& st : rep.streams) {
    const auto& ia = st.interarrival_ns;
    auto t = [&](std::uint64_t v) { return ia.count ? format_duration_ns(static_cast<double>(v)) : std::string("-"); };
    s.add({file_name(rep.captures[st.capture].file), std::string(traffic_class_name(st.traffic_class)),
           fmt::format("{}:{} -> {}:{}", format_ipv4(st.src_ip), st.src_port, format_ipv4(st.dst_ip), st.dst_port),
           fmt::format("{}", st.frames), fmt::format("{}", st.missing), fmt::format("{:.2f} %", st.loss_pct),
           fmt::format("{}", st.duplicates), fmt::format("{}", st.reordered), t(ia.p50), t(ia.p99), t(ia.max),
           format_duration_ns(st.jitter_rfc3550_ns)});
  }
  out += s.render();
  out += "  delta = plain inter-arrival time; jitter = RFC 3550 interarrival jitter, sender clock = SID x nominal period\n";
  for (const auto& st : rep.streams)
    if (st.sender_period_ns) out += "  " + sender_period_note(rep, st) + "\n";
  return out;
}

}  // namespace edgep4
