#include "bpe/dds/convert.hpp"

#include <cstddef>
#include <cstdint>

#include "bpe/runtime/validation.hpp"
#include "bpe/scenario/scenario.hpp"

namespace bpe::dds {
namespace {

// The IDL's sequence bounds follow the supported scenarios (idl/bpe.idl).
static_assert(bpe_idl_kMaxAgents == kMaxAgents, "idl/bpe.idl kMaxAgents != bpe::kMaxAgents");
static_assert(bpe_idl_kMaxDegree == kMaxAgents - 1, "idl/bpe.idl kMaxDegree != kMaxAgents - 1");
static_assert(bpe_idl_kMaxStacked == bpe_idl_kMaxDim * kMaxAgents, "kMaxStacked != 3 kMaxAgents");
static_assert(bpe_idl_kMaxLinks == kMaxAgents + 2, "idl/bpe.idl kMaxLinks != kMaxAgents + 2");
static_assert(bpe_idl_kMaxFaults == kMaxFaults, "idl/bpe.idl kMaxFaults != bpe::kMaxFaults");
static_assert(bpe_idl_kMaxRejectKinds >= kRejectKinds, "idl/bpe.idl kMaxRejectKinds too small");
static_assert(bpe_idl_kMaxRevised == kMaxRevised, "idl/bpe.idl kMaxRevised != bpe::kMaxRevised");
static_assert(bpe_idl_kMaxLinks == kMaxHeard, "idl/bpe.idl kMaxLinks != bpe::kMaxHeard");
static_assert(kMaxAgents <= kWorldId && kMaxAgents <= kMonitorId && kMaxAgents <= kEstimatorId &&
                  kMaxAgents <= kLauncherId,
              "agent ids 0..kMaxAgents-1 must not collide with the processes' ids");

template <class Seq>
bool within(const Seq& s, long bound) {
  return s._length <= static_cast<std::uint32_t>(bound) && (s._length == 0 || s._buffer != nullptr);
}

// A field added to a message changes its size: these stop the build until it is converted here
// and added to idl/bpe.idl (x86-64 / LP64 sizes).
static_assert(sizeof(void*) != 8 || sizeof(Header) == 16, "Header changed: update convert.cpp");
static_assert(sizeof(void*) != 8 || sizeof(BearingSample) == 56, "BearingSample changed");
static_assert(sizeof(void*) != 8 || sizeof(SensingMsg) == 112, "SensingMsg changed");
static_assert(sizeof(void*) != 8 || sizeof(EdgeEstimate) == 72, "EdgeEstimate changed");
static_assert(sizeof(void*) != 8 || sizeof(PastEstimate) == 104, "PastEstimate changed");
static_assert(sizeof(void*) != 8 || sizeof(EstimateMsg) == 216, "EstimateMsg changed");
static_assert(sizeof(Heard) == sizeof(bpe_idl_Heard) &&
                  offsetof(bpe_idl_Heard, sender) == offsetof(Heard, sender) &&
                  offsetof(bpe_idl_Heard, tick) == offsetof(Heard, tick),
              "Heard changed");
static_assert(sizeof(void*) != 8 || sizeof(CommandMsg) == 64, "CommandMsg changed");
static_assert(sizeof(void*) != 8 || sizeof(TruthMsg) == 128, "TruthMsg changed");
static_assert(sizeof(void*) != 8 || sizeof(ClockMsg) == 40, "ClockMsg changed");
static_assert(sizeof(void*) != 8 || sizeof(LinkStats) == 120, "LinkStats changed");
static_assert(sizeof(WindowCount) == sizeof(bpe_idl_WindowCount) &&
                  offsetof(bpe_idl_WindowCount, delivered) == offsetof(WindowCount, delivered),
              "WindowCount changed");
static_assert(sizeof(void*) != 8 || sizeof(StatusMsg) == 152, "StatusMsg changed");

// The sequence views point into const vectors; Cyclone only reads them when writing
// (_release = false: it never frees them).
dds_sequence_double view(const std::vector<double>& v) {
  dds_sequence_double s{};
  s._maximum = s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = const_cast<double*>(v.data());
  s._release = false;
  return s;
}

dds_sequence_double view(const Payload& v) {
  dds_sequence_double s{};
  s._maximum = s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = const_cast<double*>(v.data());
  s._release = false;
  return s;
}

dds_sequence_unsigned_long_long view(const std::vector<std::uint64_t>& v) {
  dds_sequence_unsigned_long_long s{};
  s._maximum = s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = const_cast<std::uint64_t*>(v.data());
  s._release = false;
  return s;
}

template <class Seq, class T>
Seq view_of(std::vector<T>& v) {
  Seq s{};
  s._maximum = s._length = static_cast<std::uint32_t>(v.size());
  s._buffer = v.data();
  s._release = false;
  return s;
}

bpe_idl_Header to_c(const Header& h) { return {h.sender, h.incarnation, h.seq}; }
Header from_c(const bpe_idl_Header& h) { return {h.sender, h.incarnation, h.seq}; }

std::vector<double> copy(const dds_sequence_double& s) {
  if (s._length == 0 || s._buffer == nullptr) return {};
  return std::vector<double>(s._buffer, s._buffer + s._length);
}

// A d-entry payload. `fits` refuses a sequence longer than kMaxDim (Payload's capacity) before
// the conversion wherever samples are validated; a longer one converts to an empty payload, which
// validation rejects as of the wrong length: never truncated to its first entries, never past
// the payload's storage.
Payload payload(const dds_sequence_double& s) {
  static_assert(Payload::capacity() == bpe_idl_kMaxDim, "Payload's capacity != idl kMaxDim");
  if (s._length == 0 || s._buffer == nullptr || s._length > Payload::capacity()) return {};
  return Payload(s._buffer, s._buffer + s._length);
}

std::vector<std::uint64_t> copy(const dds_sequence_unsigned_long_long& s) {
  if (s._length == 0 || s._buffer == nullptr) return {};
  return std::vector<std::uint64_t>(s._buffer, s._buffer + s._length);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
Wire<SensingMsg>::Wire(const SensingMsg& m) {
  c_.header = to_c(m.header);
  c_.agent = m.agent;
  c_.tick = m.tick;
  c_.t = m.t;
  bearings_.reserve(m.bearings.size());
  for (const BearingSample& b : m.bearings) {
    bearings_.push_back({b.neighbor, b.tick, b.t, view(b.g)});
  }
  c_.bearings = view_of<dds_sequence_bpe_idl_BearingSample>(bearings_);
  c_.has_fix = m.has_fix;
  c_.fix_tick = m.fix_tick;
  c_.fix_p = view(m.fix_p);
}

Wire<EstimateMsg>::Wire(const EstimateMsg& m) {
  c_.header = to_c(m.header);
  c_.agent = m.agent;
  c_.tick = m.tick;
  c_.t = m.t;
  c_.p_hat = view(m.p_hat);
  c_.v_hat = view(m.v_hat);
  c_.u = view(m.u);
  edges_.reserve(m.edges.size());
  for (const EdgeEstimate& e : m.edges) edges_.push_back({e.edge, view(e.pbar), view(e.vbar)});
  c_.edges = view_of<dds_sequence_bpe_idl_EdgeEstimate>(edges_);
  revised_.reserve(m.revised.size());
  for (const PastEstimate& r : m.revised) {
    revised_.push_back({r.tick, view(r.p_hat), view(r.v_hat), view(r.u)});
  }
  c_.revised = view_of<dds_sequence_bpe_idl_PastEstimate>(revised_);
  // The entries have the IDL struct's layout (static_assert above): viewed in place.
  c_.heard._maximum = c_.heard._length = static_cast<std::uint32_t>(m.heard.size());
  c_.heard._buffer = reinterpret_cast<bpe_idl_Heard*>(const_cast<Heard*>(m.heard.data()));
  c_.heard._release = false;
  c_.ran_at = m.ran_at;
}

Wire<CommandMsg>::Wire(const CommandMsg& m) {
  c_.header = to_c(m.header);
  c_.agent = m.agent;
  c_.tick = m.tick;
  c_.u = view(m.u);
}

Wire<TruthMsg>::Wire(const TruthMsg& m) {
  c_.header = to_c(m.header);
  c_.tick = m.tick;
  c_.t = m.t;
  c_.p = view(m.p);
  c_.v = view(m.v);
  c_.p_star = view(m.p_star);
  c_.v_star = view(m.v_star);
}

Wire<ClockMsg>::Wire(const ClockMsg& m) {
  c_.header = to_c(m.header);
  c_.tick = m.tick;
  c_.t = m.t;
  c_.state = m.state;
}

Wire<StatusMsg>::Wire(const StatusMsg& m) {
  c_.header = to_c(m.header);
  c_.role = m.role;
  c_.state = m.state;
  c_.tick = m.tick;
  c_.rejected = m.rejected;
  c_.overruns = m.overruns;
  c_.received = m.received;
  c_.delivered = m.delivered;
  c_.dropped = m.dropped;
  c_.rejected_by_kind = view(m.rejected_by_kind);
  c_.fingerprint = m.fingerprint;
  links_.reserve(m.links.size());
  for (const LinkStats& l : m.links) {
    // The window counts have the IDL struct's layout (static_assert above): viewed in place.
    dds_sequence_bpe_idl_WindowCount w{};
    w._maximum = w._length = static_cast<std::uint32_t>(l.windows.size());
    w._buffer = reinterpret_cast<bpe_idl_WindowCount*>(const_cast<WindowCount*>(l.windows.data()));
    w._release = false;
    links_.push_back({l.sender, l.received, l.delivered, l.dropped, l.rejected, l.latency_p50,
                      l.latency_p90, l.latency_p99, l.latency_mean, l.aoi_mean, l.duplicates,
                      l.superseded, w});
  }
  c_.links = view_of<dds_sequence_bpe_idl_LinkStats>(links_);
  excitation_.reserve(m.excitation.size());
  for (const EdgeExcitation& e : m.excitation) {
    excitation_.push_back({e.edge, e.level, view(e.mean_pi)});
  }
  c_.excitation = view_of<dds_sequence_bpe_idl_EdgeExcitation>(excitation_);
}

// ---------------------------------------------------------------------------------------------
bool fits(const bpe_idl_SensingMsg& c) {
  if (!within(c.bearings, bpe_idl_kMaxDegree) || !within(c.fix_p, bpe_idl_kMaxDim)) return false;
  for (std::uint32_t k = 0; k < c.bearings._length; ++k) {
    if (!within(c.bearings._buffer[k].g, bpe_idl_kMaxDim)) return false;
  }
  return true;
}

bool fits(const bpe_idl_EstimateMsg& c) {
  if (!within(c.p_hat, bpe_idl_kMaxDim) || !within(c.v_hat, bpe_idl_kMaxDim) ||
      !within(c.u, bpe_idl_kMaxDim) || !within(c.edges, bpe_idl_kMaxDegree) ||
      !within(c.revised, bpe_idl_kMaxRevised) || !within(c.heard, bpe_idl_kMaxLinks)) {
    return false;
  }
  for (std::uint32_t k = 0; k < c.revised._length; ++k) {
    const bpe_idl_PastEstimate& r = c.revised._buffer[k];
    if (!within(r.p_hat, bpe_idl_kMaxDim) || !within(r.v_hat, bpe_idl_kMaxDim) ||
        !within(r.u, bpe_idl_kMaxDim)) {
      return false;
    }
  }
  for (std::uint32_t k = 0; k < c.edges._length; ++k) {
    const bpe_idl_EdgeEstimate& e = c.edges._buffer[k];
    if (!within(e.pbar, bpe_idl_kMaxDim) || !within(e.vbar, bpe_idl_kMaxDim)) return false;
  }
  return true;
}

bool fits(const bpe_idl_CommandMsg& c) { return within(c.u, bpe_idl_kMaxDim); }

bool fits(const bpe_idl_TruthMsg& c) {
  return within(c.p, bpe_idl_kMaxStacked) && within(c.v, bpe_idl_kMaxStacked) &&
         within(c.p_star, bpe_idl_kMaxStacked) && within(c.v_star, bpe_idl_kMaxStacked);
}

bool fits(const bpe_idl_ClockMsg&) { return true; }

bool fits(const bpe_idl_StatusMsg& c) {
  if (!within(c.rejected_by_kind, bpe_idl_kMaxRejectKinds) || !within(c.links, bpe_idl_kMaxLinks)) {
    return false;
  }
  if (!within(c.excitation, bpe_idl_kMaxDegree)) return false;
  for (std::uint32_t k = 0; k < c.excitation._length; ++k) {
    if (!within(c.excitation._buffer[k].mean_pi, bpe_idl_kMaxPiEntries)) return false;
  }
  for (std::uint32_t k = 0; k < c.links._length; ++k) {
    if (!within(c.links._buffer[k].windows, bpe_idl_kMaxFaults)) return false;
  }
  return true;
}

void from_wire(const bpe_idl_SensingMsg& c, SensingMsg& m) {
  m.header = from_c(c.header);
  m.agent = c.agent;
  m.tick = c.tick;
  m.t = c.t;
  m.bearings.clear();
  m.bearings.reserve(c.bearings._length);
  for (std::uint32_t k = 0; k < c.bearings._length; ++k) {
    const bpe_idl_BearingSample& b = c.bearings._buffer[k];
    m.bearings.push_back({b.neighbor, b.tick, b.t, payload(b.g)});
  }
  m.has_fix = c.has_fix;
  m.fix_tick = c.fix_tick;
  m.fix_p = payload(c.fix_p);
}

void from_wire(const bpe_idl_EstimateMsg& c, EstimateMsg& m) {
  m.header = from_c(c.header);
  m.agent = c.agent;
  m.tick = c.tick;
  m.t = c.t;
  m.p_hat = payload(c.p_hat);
  m.v_hat = payload(c.v_hat);
  m.u = payload(c.u);
  m.edges.clear();
  m.edges.reserve(c.edges._length);
  for (std::uint32_t k = 0; k < c.edges._length; ++k) {
    const bpe_idl_EdgeEstimate& e = c.edges._buffer[k];
    m.edges.push_back({e.edge, payload(e.pbar), payload(e.vbar)});
  }
  m.revised.clear();
  m.revised.reserve(c.revised._length);
  for (std::uint32_t k = 0; k < c.revised._length; ++k) {
    const bpe_idl_PastEstimate& r = c.revised._buffer[k];
    m.revised.push_back({r.tick, payload(r.p_hat), payload(r.v_hat), payload(r.u)});
  }
  m.heard.clear();
  if (c.heard._length > 0 && c.heard._buffer != nullptr) {
    m.heard.reserve(c.heard._length);
    for (std::uint32_t k = 0; k < c.heard._length; ++k) {
      m.heard.push_back({c.heard._buffer[k].sender, c.heard._buffer[k].tick});
    }
  }
  m.ran_at = c.ran_at;
}

void from_wire(const bpe_idl_CommandMsg& c, CommandMsg& m) {
  m.header = from_c(c.header);
  m.agent = c.agent;
  m.tick = c.tick;
  m.u = payload(c.u);
}

void from_wire(const bpe_idl_TruthMsg& c, TruthMsg& m) {
  m.header = from_c(c.header);
  m.tick = c.tick;
  m.t = c.t;
  m.p = copy(c.p);
  m.v = copy(c.v);
  m.p_star = copy(c.p_star);
  m.v_star = copy(c.v_star);
}

void from_wire(const bpe_idl_ClockMsg& c, ClockMsg& m) {
  m.header = from_c(c.header);
  m.tick = c.tick;
  m.t = c.t;
  m.state = c.state;
}

void from_wire(const bpe_idl_StatusMsg& c, StatusMsg& m) {
  m.header = from_c(c.header);
  m.role = c.role;
  m.state = c.state;
  m.tick = c.tick;
  m.rejected = c.rejected;
  m.overruns = c.overruns;
  m.received = c.received;
  m.delivered = c.delivered;
  m.dropped = c.dropped;
  m.rejected_by_kind = copy(c.rejected_by_kind);
  m.fingerprint = c.fingerprint;
  m.links.clear();
  m.links.reserve(c.links._length);
  for (std::uint32_t k = 0; k < c.links._length; ++k) {
    const bpe_idl_LinkStats& l = c.links._buffer[k];
    LinkStats& out = m.links.emplace_back();
    out = {l.sender,
           l.received,
           l.delivered,
           l.dropped,
           l.rejected,
           l.latency_p50,
           l.latency_p90,
           l.latency_p99,
           l.latency_mean,
           l.aoi_mean,
           l.duplicates,
           l.superseded,
           {}};
    out.windows.reserve(l.windows._length);
    for (std::uint32_t w = 0; w < l.windows._length; ++w) {
      out.windows.push_back({l.windows._buffer[w].sent, l.windows._buffer[w].delivered});
    }
  }
  m.excitation.clear();
  m.excitation.reserve(c.excitation._length);
  for (std::uint32_t k = 0; k < c.excitation._length; ++k) {
    const bpe_idl_EdgeExcitation& e = c.excitation._buffer[k];
    m.excitation.push_back({e.edge, e.level, copy(e.mean_pi)});
  }
}

}  // namespace bpe::dds
