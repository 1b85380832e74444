// Stored samples to messages and back, with Cyclone's CDR stream functions (no participant).
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>

#include <bit>
#include <cstdlib>
#include <cstring>
#include <string>
#include <type_traits>

#include "bpe/dds/convert.hpp"
#include "bpe/record/bag.hpp"

namespace bpe::record {
namespace {

// Encapsulation identifiers (big-endian on the wire; q_protocol.h).
constexpr std::uint16_t kCdrBe = 0x0000, kCdrLe = 0x0001, kCdr2Be = 0x0006, kCdr2Le = 0x0007,
                        kDCdr2Be = 0x0008, kDCdr2Le = 0x0009;
constexpr std::uint32_t kXcdr1 = 1, kXcdr2 = 2;  // CDR_ENC_VERSION_1, _2
constexpr bool kNativeLittle = std::endian::native == std::endian::little;

template <class Msg>
using C = typename bpe::dds::Wire<Msg>::C;

template <class Msg>
const dds_topic_descriptor_t* desc() {
  return bpe::dds::Wire<Msg>::descriptor();
}

template <class Msg>
std::optional<AnyMsg> decode_as(const std::uint8_t* data, std::size_t size, std::string* error) {
  auto fail = [&](const std::string& e) -> std::optional<AnyMsg> {
    if (error != nullptr) *error = e;
    return std::nullopt;
  };
  if (size < 4) return fail("sample of " + std::to_string(size) + " bytes (no CDR header)");
  if (size > (1u << 30)) return fail("sample of " + std::to_string(size) + " bytes");
  const std::uint16_t enc = static_cast<std::uint16_t>((data[0] << 8) | data[1]);
  std::uint32_t xcdr = 0;
  bool little = false;
  switch (enc) {
    case kCdrBe:
    case kCdrLe:
      xcdr = kXcdr1;
      little = enc == kCdrLe;
      break;
    case kCdr2Be:
    case kCdr2Le:
    case kDCdr2Be:
    case kDCdr2Le:
      xcdr = kXcdr2;
      little = (enc & 1) != 0;
      break;
    default:
      return fail("unknown CDR encapsulation 0x" + std::to_string(enc));
  }
  const std::uint32_t padding = data[3] & 3u;
  if (size - 4 < padding) return fail("CDR padding longer than the sample");
  auto payload_size = static_cast<std::uint32_t>(size - 4 - padding);
  // The normalizer works in place (byte swap) and checks every length against the buffer.
  std::vector<char> buf(data + 4, data + 4 + payload_size);
  const dds_topic_descriptor_t* d = desc<Msg>();
  std::uint32_t off = 0;
  if (dds_stream_normalize_data(buf.data(), &off, payload_size, little != kNativeLittle, xcdr,
                                d->m_ops) == nullptr) {
    return fail("corrupt or truncated CDR for " + std::string(d->m_typename));
  }
  void* c = std::calloc(1, d->m_size);
  if (c == nullptr) return fail("out of memory");
  dds_istream_t is;
  dds_istream_init(&is, payload_size, buf.data(), xcdr);
  dds_stream_read(&is, static_cast<char*>(c), d->m_ops);
  dds_istream_fini(&is);
  Msg m;
  const auto& typed = *static_cast<const C<Msg>*>(c);
  const bool ok = bpe::dds::fits(typed);
  if (ok) bpe::dds::from_wire(typed, m);
  dds_stream_free_sample(c, d->m_ops);
  std::free(c);
  if (!ok) return fail("a sequence beyond its IDL bound");
  return AnyMsg(std::move(m));
}

// The XCDR version Cyclone writes a type with: 2 for appendable / mutable types, 1 otherwise.
std::uint32_t xcdr_of(const dds_topic_descriptor_t* d) {
  return dds_stream_minimum_xcdr_version(d->m_ops) == kXcdr2 ? kXcdr2 : kXcdr1;
}

}  // namespace

const char* topic_name(int topic) {
  static const char* kNames[kTopics] = {"bpe_sensing", "bpe_estimate", "bpe_command",
                                        "bpe_truth",   "bpe_clock",    "bpe_status"};
  return topic >= 0 && topic < kTopics ? kNames[topic] : "unknown";
}

int topic_index(const std::string& name) {
  for (int k = 0; k < kTopics; ++k) {
    if (name == topic_name(k)) return k;
  }
  return -1;
}

std::optional<AnyMsg> decode(int topic, const std::uint8_t* data, std::size_t size,
                             std::string* error) {
  switch (topic) {
    case 0:
      return decode_as<SensingMsg>(data, size, error);
    case 1:
      return decode_as<EstimateMsg>(data, size, error);
    case 2:
      return decode_as<CommandMsg>(data, size, error);
    case 3:
      return decode_as<TruthMsg>(data, size, error);
    case 4:
      return decode_as<ClockMsg>(data, size, error);
    case 5:
      return decode_as<StatusMsg>(data, size, error);
    default:
      if (error != nullptr) *error = "unknown topic " + std::to_string(topic);
      return std::nullopt;
  }
}

std::vector<std::uint8_t> encode(const AnyMsg& any) {
  return std::visit(
      [](const auto& m) {
        using Msg = std::decay_t<decltype(m)>;
        const dds_topic_descriptor_t* d = desc<Msg>();
        const std::uint32_t xcdr = xcdr_of(d);
        const bpe::dds::Wire<Msg> wire(m);
        dds_ostream_t os;
        dds_ostream_init(&os, 0, xcdr);
        dds_stream_write(&os, reinterpret_cast<const char*>(wire.sample()), d->m_ops);
        const std::uint32_t pad = (4u - (os.m_index % 4u)) % 4u;
        std::uint16_t enc = 0;
        if (xcdr == kXcdr2) {
          enum ddsi_sertype_extensibility ext = DDSI_SERTYPE_EXT_FINAL;
          enc = dds_stream_extensibility(d->m_ops, &ext) && ext == DDSI_SERTYPE_EXT_APPENDABLE
                    ? kDCdr2Be
                    : kCdr2Be;
        } else {
          enc = kCdrBe;
        }
        if (kNativeLittle) enc |= 1;
        std::vector<std::uint8_t> out(4 + os.m_index + pad, 0);
        out[0] = static_cast<std::uint8_t>(enc >> 8);
        out[1] = static_cast<std::uint8_t>(enc & 0xff);
        out[3] = xcdr == kXcdr2 ? static_cast<std::uint8_t>(pad) : 0;
        if (os.m_index > 0) std::memcpy(out.data() + 4, os.m_buffer, os.m_index);
        dds_ostream_fini(&os);
        return out;
      },
      any);
}

const Header& header_of(const AnyMsg& m) {
  return std::visit([](const auto& x) -> const Header& { return x.header; }, m);
}

std::int32_t agent_of(const AnyMsg& m) {
  return std::visit(
      [](const auto& x) -> std::int32_t {
        if constexpr (requires { x.agent; }) {
          return x.agent;
        } else {
          return -1;
        }
      },
      m);
}

std::int64_t tick_of(const AnyMsg& m) {
  return std::visit([](const auto& x) -> std::int64_t { return x.tick; }, m);
}

}  // namespace bpe::record
