#pragma once
// THE description of every byte EdgeP4 puts on or reads from the wire.
//
// The P4 header declarations, the MicroC offsets, the frame decoder, the Wireshark
// dissector and the documentation are all generated from or computed with the tables
// below. No other file may spell out an offset or a width: if a layout changes, it
// changes here and everything follows.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace edgep4::wire {

// ---------------------------------------------------------------------------
// Field tables. Every header EdgeP4 reads or writes, its own and the carriers around it, is
// one ordered list of fields with their widths in bits; offsets, sizes, the P4 header
// declarations and the dissector are computed from these lists, and frame code reads and
// writes through field_get/field_set below (no hand-written offset or shift anywhere).
struct FieldSpec {
  std::string_view name;  // the P4 field name, the dissector's field name
  unsigned bits;
  bool is_signed;
  std::string_view description;
};

// Carrier protocols: standard layouts (IEEE 802.3, 802.1Q, RFC 791, RFC 768).
enum class EthernetField : unsigned { dst_addr, src_addr, ether_type };
inline constexpr std::array<FieldSpec, 3> kEthernetFields{{
    {"dst_addr", 48, false, "destination MAC"},
    {"src_addr", 48, false, "source MAC"},
    {"ether_type", 16, false, "EtherType (0x8100: an 802.1Q tag follows)"},
}};
// The tag after an Ethernet header whose EtherType is 0x8100: TCI, then the inner EtherType.
enum class VlanField : unsigned { pcp, dei, vid, ether_type };
inline constexpr std::array<FieldSpec, 4> kVlanTagFields{{
    {"pcp", 3, false, "priority code point"},
    {"dei", 1, false, "drop eligible indicator"},
    {"vid", 12, false, "VLAN id"},
    {"ether_type", 16, false, "inner EtherType"},
}};
enum class Ipv4Field : unsigned {
  version, ihl, dscp, ecn, total_len, identification, flag_reserved, flag_df, flag_mf, frag_offset,
  ttl, protocol, hdr_checksum, src_addr, dst_addr
};
inline constexpr std::array<FieldSpec, 15> kIpv4Fields{{
    {"version", 4, false, "IP version (4)"},
    {"ihl", 4, false, "header length in 32-bit words"},
    {"dscp", 6, false, "differentiated services code point"},
    {"ecn", 2, false, "explicit congestion notification"},
    {"total_len", 16, false, "IPv4 packet length in bytes"},
    {"identification", 16, false, "fragment identification"},
    {"flag_reserved", 1, false, "reserved flag"},
    {"flag_df", 1, false, "don't fragment"},
    {"flag_mf", 1, false, "more fragments"},
    {"frag_offset", 13, false, "fragment offset in 8-byte units"},
    {"ttl", 8, false, "time to live"},
    {"protocol", 8, false, "payload protocol (17: UDP)"},
    {"hdr_checksum", 16, false, "header checksum"},
    {"src_addr", 32, false, "source address"},
    {"dst_addr", 32, false, "destination address"},
}};
enum class UdpField : unsigned { src_port, dst_port, length, checksum };
inline constexpr std::array<FieldSpec, 4> kUdpFields{{
    {"src_port", 16, false, "source port"},
    {"dst_port", 16, false, "destination port"},
    {"length", 16, false, "UDP header and payload in bytes"},
    {"checksum", 16, false, "checksum over pseudo-header, header and payload (0: none)"},
}};

// coordinate_metadata (paper Table 1): 16-bit big-endian fields, fixed part then FSR cells.
enum class CoordField : unsigned { sid, tid, x, y, z, qx, qy, qz, qw, b1, b2 };

inline constexpr std::array<FieldSpec, 11> kCoordinateFixedFields{{
    {"sid", 16, false, "sequence id, one per packet from the sender"},
    {"tid", 16, false, "task id (bits 13..0) and grip status (bits 15..14)"},
    {"x", 16, true, "position x, fixed point (scales.position_units_per_mm)"},
    {"y", 16, true, "position y, fixed point"},
    {"z", 16, true, "position z, fixed point"},
    {"qx", 16, true, "orientation quaternion x, fixed point (scales.quaternion_units)"},
    {"qy", 16, true, "orientation quaternion y"},
    {"qz", 16, true, "orientation quaternion z"},
    {"qw", 16, true, "orientation quaternion w"},
    {"b1", 16, false, "stylus button 1 (gripper close)"},
    {"b2", 16, false, "stylus button 2 (gripper open)"},
}};

// telemetry: appended by the switch's egress after coordinate_metadata.
enum class TelemetryField : unsigned { ingress_ts, egress_ts, packet_length, ingress_port, egress_port, flags };

inline constexpr std::array<FieldSpec, 6> kTelemetryFields{{
    {"ingress_ts", 64, false, "ingress timestamp (unit set by the target, see telemetry clocks)"},
    {"egress_ts", 64, false, "egress timestamp (same clock as ingress_ts)"},
    {"packet_length", 16, false, "frame length at ingress in bytes, without FCS and telemetry"},
    {"ingress_port", 16, false, "ingress port number"},
    {"egress_port", 16, false, "egress port number"},
    {"flags", 16, false, "bits 15..12 version, 11..8 clock, 7..4 task kind, 3..0 flags"},
}};

// Which table an enum indexes.
template <class E> struct FieldTable;
template <> struct FieldTable<EthernetField> { static constexpr const auto& fields = kEthernetFields; };
template <> struct FieldTable<VlanField> { static constexpr const auto& fields = kVlanTagFields; };
template <> struct FieldTable<Ipv4Field> { static constexpr const auto& fields = kIpv4Fields; };
template <> struct FieldTable<UdpField> { static constexpr const auto& fields = kUdpFields; };
template <> struct FieldTable<CoordField> { static constexpr const auto& fields = kCoordinateFixedFields; };
template <> struct FieldTable<TelemetryField> { static constexpr const auto& fields = kTelemetryFields; };

template <class E>
constexpr const FieldSpec& field_spec(E f) { return FieldTable<E>::fields[static_cast<unsigned>(f)]; }
template <class E>
constexpr unsigned field_bits(E f) { return field_spec(f).bits; }
template <class E>
constexpr unsigned field_bit_offset(E f) {
  unsigned off = 0;
  for (unsigned i = 0; i < static_cast<unsigned>(f); ++i) off += FieldTable<E>::fields[i].bits;
  return off;
}
// Byte offset of a field that starts on a byte boundary (all but the sub-byte carrier fields).
template <class E>
constexpr unsigned field_offset(E f) { return field_bit_offset(f) / 8; }
template <class E>
constexpr unsigned header_bytes() {
  unsigned bits = 0;
  for (const auto& f : FieldTable<E>::fields) bits += f.bits;
  return bits / 8;
}

// Big-endian read and write of one field of a header starting at `h`; widths up to 64 bits.
// Constant arguments fold to the same loads and shifts one would write by hand.
template <auto F>
inline std::uint64_t field_get(const std::uint8_t* h) {
  constexpr unsigned off = field_bit_offset(F), bits = field_bits(F);
  static_assert(bits >= 1 && bits <= 64 && (bits == 64 ? off % 8 == 0 : (off % 8) + bits <= 64));
  constexpr unsigned first = off / 8, last = (off + bits - 1) / 8, tail = (last + 1) * 8 - (off + bits);
  std::uint64_t v = 0;
  for (unsigned i = first; i <= last; ++i) v = (v << 8) | h[i];
  if constexpr (bits == 64) return v;
  else return (v >> tail) & ((std::uint64_t{1} << bits) - 1);
}
template <auto F>
inline void field_set(std::uint8_t* h, std::uint64_t value) {
  constexpr unsigned off = field_bit_offset(F), bits = field_bits(F);
  static_assert(bits >= 1 && bits <= 64 && (bits == 64 ? off % 8 == 0 : (off % 8) + bits <= 64));
  constexpr unsigned first = off / 8, last = (off + bits - 1) / 8, tail = (last + 1) * 8 - (off + bits);
  if constexpr (bits == 64) {
    for (unsigned i = 0; i < 8; ++i) h[first + i] = static_cast<std::uint8_t>(value >> (56 - 8 * i));
  } else {
    constexpr std::uint64_t mask = ((std::uint64_t{1} << bits) - 1) << tail;
    std::uint64_t v = 0;
    for (unsigned i = first; i <= last; ++i) v = (v << 8) | h[i];
    v = (v & ~mask) | ((value << tail) & mask);
    for (unsigned i = last + 1; i-- > first;) {
      h[i] = static_cast<std::uint8_t>(v);
      v >>= 8;
    }
  }
}

inline constexpr unsigned kEthernetHeaderBytes = header_bytes<EthernetField>();
inline constexpr unsigned kVlanTagBytes = header_bytes<VlanField>();
inline constexpr unsigned kIpv4MinHeaderBytes = header_bytes<Ipv4Field>();  // without options
inline constexpr unsigned kUdpHeaderBytes = header_bytes<UdpField>();
inline constexpr unsigned kIpv4HeaderWordBytes = 4;   // the unit of ihl
inline constexpr unsigned kIpv4FragmentUnitBytes = 8; // the unit of frag_offset
inline constexpr unsigned kEthernetFcsBytes = 4;      // on the wire, never in captures
inline constexpr unsigned kMacAddressBytes = field_bits(EthernetField::dst_addr) / 8;
inline constexpr std::uint16_t kEtherTypeIpv4 = 0x0800;
inline constexpr std::uint16_t kEtherTypeVlan = 0x8100;
inline constexpr std::uint8_t kIpv4Version = 4;
inline constexpr std::uint8_t kIpProtoUdp = 17;
// The paper's lab sent haptic data 10.0.0.1:18005 -> 10.0.0.2:18007; we keep those defaults.
inline constexpr std::uint16_t kDefaultUdpPort = 18007;
inline constexpr std::uint16_t kDefaultUdpSourcePort = 18005;

// FSR cells follow the fixed part: f0 ... f(N-1), 16-bit unsigned ADC counts, row-major.
inline constexpr unsigned kFsrFieldBits = 16;
inline constexpr unsigned kMaxFsrCells = 256;  // a 16x16 array; bounds the per-packet state

constexpr unsigned coordinate_field_offset(CoordField f) { return field_offset(f); }
// Range of the signed position fields x, y, z (the pose correction saturates to it).
inline constexpr unsigned kPositionBits = field_bits(CoordField::x);
inline constexpr std::int64_t kPositionMax = (std::int64_t{1} << (kPositionBits - 1)) - 1;
inline constexpr std::int64_t kPositionMin = -(std::int64_t{1} << (kPositionBits - 1));
static_assert(field_bits(CoordField::y) == kPositionBits && field_bits(CoordField::z) == kPositionBits &&
              field_spec(CoordField::x).is_signed);
inline constexpr unsigned kCoordinateFixedBytes = header_bytes<CoordField>();
constexpr unsigned fsr_field_offset(unsigned cell) { return kCoordinateFixedBytes + cell * (kFsrFieldBits / 8); }
constexpr unsigned coordinate_metadata_bytes(unsigned fsr_cells) { return fsr_field_offset(fsr_cells); }

// TID: the low 14 bits select the task; the pose-correction switch reports the grip
// status to the operator in the top two bits (the paper reuses TID for this). Hosts
// send status 0. Keeping the task id intact lets the operator's switch still bind it.
inline constexpr std::uint16_t kTaskIdMask = 0x3FFF;
inline constexpr unsigned kGripStatusShift = 14;
enum class GripStatus : std::uint16_t { none = 0, grip_ok = 1, no_tool = 2, corrected = 3 };
inline constexpr std::array<GripStatus, 4> kGripStatuses{GripStatus::none, GripStatus::grip_ok, GripStatus::no_tool,
                                                         GripStatus::corrected};
constexpr std::string_view grip_status_name(GripStatus s) {
  switch (s) {
    case GripStatus::none: return "none";
    case GripStatus::grip_ok: return "grip_ok";
    case GripStatus::no_tool: return "no_tool";
    case GripStatus::corrected: return "corrected";
  }
  return "unknown";
}
constexpr std::uint16_t task_id_of(std::uint16_t tid) { return tid & kTaskIdMask; }
constexpr GripStatus grip_status_of(std::uint16_t tid) { return static_cast<GripStatus>(tid >> kGripStatusShift); }
constexpr std::uint16_t with_grip_status(std::uint16_t tid, GripStatus s) {
  return static_cast<std::uint16_t>(task_id_of(tid) | (static_cast<std::uint16_t>(s) << kGripStatusShift));
}

constexpr unsigned telemetry_field_offset(TelemetryField f) { return field_offset(f); }
inline constexpr unsigned kTelemetryBytes = header_bytes<TelemetryField>();

// telemetry.flags
inline constexpr std::uint16_t kTelemetryVersion = 1;
inline constexpr unsigned kTelemetryVersionShift = 12;
inline constexpr unsigned kTelemetryTaskShift = 4;
enum class TaskKind : std::uint16_t { forward = 0, pose_correction = 1, tremor_suppression = 2 };
inline constexpr std::array<TaskKind, 3> kTaskKinds{TaskKind::forward, TaskKind::pose_correction,
                                                    TaskKind::tremor_suppression};
// The one spelling of each task kind: tasks files, decisions.csv, frame CSV, the dissector.
constexpr std::string_view task_kind_name(TaskKind k) {
  switch (k) {
    case TaskKind::forward: return "forward";
    case TaskKind::pose_correction: return "pose_correction";
    case TaskKind::tremor_suppression: return "tremor_suppression";
  }
  return "unknown";  // a telemetry nibble this build does not know
}
constexpr std::optional<TaskKind> task_kind_from_name(std::string_view s) {
  for (TaskKind k : kTaskKinds)
    if (task_kind_name(k) == s) return k;
  return std::nullopt;
}
inline constexpr std::uint16_t kFlagClone = 1u << 0;           // pose-correction clone sent to the robot
inline constexpr std::uint16_t kFlagForcedButtons = 1u << 1;   // tremor filter passed it: buttons changed
inline constexpr std::uint16_t kFlagForcedHeartbeat = 1u << 2; // tremor filter passed it: heartbeat due
// Bits 11..8 say which clock ingress_ts/egress_ts count in, so that a capture tells
// `analyze` how to read itself (a configured clock still wins). 0: not stated.
inline constexpr unsigned kTelemetryClockShift = 8;
// linux_mono: the eBPF target's bpf_ktime_get_ns(), CLOCK_MONOTONIC nanoseconds of one host.
enum class TelemetryClockKind : std::uint16_t { unstated = 0, ns = 1, bmv2_us = 2, agilio_mac = 3, linux_mono = 4 };
inline constexpr unsigned kTelemetryClockKinds = 5;
constexpr std::uint16_t telemetry_flags(TaskKind kind, std::uint16_t flags,
                                        TelemetryClockKind clock = TelemetryClockKind::unstated) {
  return static_cast<std::uint16_t>((kTelemetryVersion << kTelemetryVersionShift) |
                                    (static_cast<std::uint16_t>(clock) << kTelemetryClockShift) |
                                    (static_cast<std::uint16_t>(kind) << kTelemetryTaskShift) | (flags & 0xF));
}
// The names are those of `analyze`'s clock formats (lib/wire/telemetry_clock.h).
constexpr std::string_view telemetry_clock_name(TelemetryClockKind k) {
  switch (k) {
    case TelemetryClockKind::unstated: return "unstated";
    case TelemetryClockKind::ns: return "ns";
    case TelemetryClockKind::bmv2_us: return "bmv2_us";
    case TelemetryClockKind::agilio_mac: return "agilio_mac";
    case TelemetryClockKind::linux_mono: return "linux_mono";
  }
  return "unstated";
}
// A clock nibble this build does not know reads as unstated.
constexpr TelemetryClockKind telemetry_clock_of(std::uint16_t flags) {
  const unsigned v = (flags >> kTelemetryClockShift) & 0xF;
  return v < kTelemetryClockKinds ? static_cast<TelemetryClockKind>(v) : TelemetryClockKind::unstated;
}
constexpr unsigned telemetry_version_of(std::uint16_t flags) { return flags >> kTelemetryVersionShift; }
constexpr TaskKind telemetry_task_of(std::uint16_t flags) {
  return static_cast<TaskKind>((flags >> kTelemetryTaskShift) & 0xF);
}

// ---------------------------------------------------------------------------
// Run-time view of a header for code generators (P4 declarations, dissector, docs).
struct LaidOutField {
  std::string name;
  unsigned bits;
  bool is_signed;
  unsigned byte_offset;
  std::string description;
};
struct HeaderLayout {
  std::string name;  // P4 header type name without "_t"
  std::vector<LaidOutField> fields;
  unsigned size_bytes = 0;
};
HeaderLayout coordinate_metadata_layout(unsigned fsr_cells);
HeaderLayout telemetry_layout();

// Frame arithmetic for one EdgeP4 frame as captured (no FCS).
struct FrameSize {
  unsigned ethernet, vlan, ipv4, udp, coordinate_metadata, telemetry;
  unsigned total() const { return ethernet + vlan + ipv4 + udp + coordinate_metadata + telemetry; }
  unsigned on_wire() const { return total() + kEthernetFcsBytes; }
};
FrameSize frame_size(unsigned fsr_cells, bool vlan, bool telemetry);

}  // namespace edgep4::wire
