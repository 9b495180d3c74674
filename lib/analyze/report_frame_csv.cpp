#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <optional>

#include "report_output.h"
#include "output_file.h"
#include "error.h"
#include "fixed_point.h"

namespace edgep4 {

namespace {
std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

}  // namespace

struct FrameCsvWriter::Impl {
  std::optional<OutputFile> out;
  fmt::memory_buffer row;
  const std::string* last_capture = nullptr;
  std::string quoted_capture;
  double units_per_mm = 100.0;
};

const char* FrameCsvWriter::header() {
  return "capture,frame,capture_time_ns,frame_bytes,sid,tid,task_id,grip_status,class,telemetry,"
         "ingress_port,egress_port,task_kind,flags,residence_ns,x_mm,y_mm,z_mm\n";
}

FrameCsvWriter::FrameCsvWriter(const std::filesystem::path& file, const std::string& option)
    : impl_(std::make_unique<Impl>()) {
  impl_->out.emplace(file, option);
  impl_->out->write(header());
}

FrameCsvWriter::~FrameCsvWriter() = default;

void FrameCsvWriter::write(const FrameRecord& r) {
  Impl& m = *impl_;
  if (r.capture_name != m.last_capture) {
    m.last_capture = r.capture_name;
    m.quoted_capture = csv_field(r.capture_name ? *r.capture_name : std::string());
    m.units_per_mm = r.units_per_mm;
  }
  const DecodedFrame& d = *r.frame;
  const CoordinateMetadata& c = d.coordinates;
  m.row.clear();
  auto it = std::back_inserter(m.row);
  fmt::format_to(it, "{},{},{},{},{},{},{},{},{},", m.quoted_capture, r.frame_number, r.capture_ns, r.frame_bytes,
                 c.sid, c.tid, wire::task_id_of(c.tid), static_cast<unsigned>(wire::grip_status_of(c.tid)),
                 traffic_class_name(r.traffic_class));
  if (d.has_telemetry) {
    fmt::format_to(it, "1,{},{},{},{},", d.telemetry.ingress_port, d.telemetry.egress_port,
                   wire::task_kind_name(wire::telemetry_task_of(d.telemetry.flags)), d.telemetry.flags);
  } else {
    fmt::format_to(it, "0,,,,,");
  }
  if (r.has_residence) fmt::format_to(it, "{}", r.residence_ns);
  fmt::format_to(it, ",{},{},{}\n", from_fixed16(c.x, m.units_per_mm), from_fixed16(c.y, m.units_per_mm),
                 from_fixed16(c.z, m.units_per_mm));
  m.out->write(std::string_view(m.row.data(), m.row.size()));
  ++rows_;
}

OutputFile& FrameCsvWriter::file() { return *impl_->out; }

void FrameCsvWriter::commit() { impl_->out->commit(); }

}  // namespace edgep4
