#pragma once
// Conversion between the runtime's messages (runtime/messages.hpp) and the idlc-generated C types
// (idl/bpe.idl), both ways, bit for bit. The only place that knows both layouts: a field added to
// a message is added here and in bpe.idl.
//
// Wire<Msg> is a view for writing: the C struct points into the message's vectors (no copy), so a
// Wire must not outlive the message it was made from.

#include <bpe.h>

#include <vector>

#include "bpe/runtime/messages.hpp"

namespace bpe::dds {

template <class Msg>
class Wire;

template <>
class Wire<SensingMsg> {
 public:
  using C = bpe_idl_SensingMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_SensingMsg_desc; }
  explicit Wire(const SensingMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
  std::vector<bpe_idl_BearingSample> bearings_;
};

template <>
class Wire<EstimateMsg> {
 public:
  using C = bpe_idl_EstimateMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_EstimateMsg_desc; }
  explicit Wire(const EstimateMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
  std::vector<bpe_idl_EdgeEstimate> edges_;
  std::vector<bpe_idl_PastEstimate> revised_;
};

template <>
class Wire<CommandMsg> {
 public:
  using C = bpe_idl_CommandMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_CommandMsg_desc; }
  explicit Wire(const CommandMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
};

template <>
class Wire<TruthMsg> {
 public:
  using C = bpe_idl_TruthMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_TruthMsg_desc; }
  explicit Wire(const TruthMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
};

template <>
class Wire<ClockMsg> {
 public:
  using C = bpe_idl_ClockMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_ClockMsg_desc; }
  explicit Wire(const ClockMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
};

template <>
class Wire<StatusMsg> {
 public:
  using C = bpe_idl_StatusMsg;
  static const dds_topic_descriptor_t* descriptor() { return &bpe_idl_StatusMsg_desc; }
  explicit Wire(const StatusMsg& m);
  const C* sample() const { return &c_; }

 private:
  C c_{};
  std::vector<bpe_idl_LinkStats> links_;
  std::vector<bpe_idl_EdgeExcitation> excitation_;
};

// ---- From the wire (copies into the message).
/// Every sequence of `c` within its IDL bound (idl/bpe.idl). Cyclone already refuses longer ones
/// on the wire; the bus checks again before converting (and the fuzz harness feeds C samples that
/// never crossed the wire).
bool fits(const bpe_idl_SensingMsg& c);
bool fits(const bpe_idl_EstimateMsg& c);
bool fits(const bpe_idl_CommandMsg& c);
bool fits(const bpe_idl_TruthMsg& c);
bool fits(const bpe_idl_ClockMsg& c);
bool fits(const bpe_idl_StatusMsg& c);

void from_wire(const bpe_idl_SensingMsg& c, SensingMsg& m);
void from_wire(const bpe_idl_EstimateMsg& c, EstimateMsg& m);
void from_wire(const bpe_idl_CommandMsg& c, CommandMsg& m);
void from_wire(const bpe_idl_TruthMsg& c, TruthMsg& m);
void from_wire(const bpe_idl_ClockMsg& c, ClockMsg& m);
void from_wire(const bpe_idl_StatusMsg& c, StatusMsg& m);

}  // namespace bpe::dds
