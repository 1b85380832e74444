#pragma once
// DDS Security (OMG DDS-Security 1.1, Cyclone's builtin plugins): authentication
// (DDS:Auth:PKI-DH), access control (DDS:Access:Permissions) and cryptography
// (DDS:Crypto:AES-GCM-GMAC) for the participant of a bpe process.
//
// The credentials of a run are made by deploy/security/make-credentials.sh: one CA, a signed
// governance document, and per process (world, monitor, record, agent-N) an identity certificate,
// its private key and signed permissions. enable_security() creates the process's DDS domain with
// Cyclone's <Security> configuration section added to CYCLONEDDS_URI, so that the participant
// the bus creates on that domain afterwards authenticates, is access controlled and encrypts
// (Cyclone applies a domain's security configuration to every participant of the domain).
// deploy/README.md, "DDS Security", documents the files and the permissions.

#include <dds/dds.h>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "bpe/dds/qos.hpp"

namespace bpe::dds {

/// The files of one process's identity (absolute paths).
struct SecurityFiles {
  std::string identity_ca;     ///< ca_cert.pem
  std::string certificate;     ///< NAME/cert.pem
  std::string private_key;     ///< NAME/key.pem
  std::string permissions_ca;  ///< ca_cert.pem (one CA signs identities and documents)
  std::string governance;      ///< governance.p7s
  std::string permissions;     ///< NAME/permissions.p7s
};

/// The identity name of a process: "world", "monitor", "record", or "agent-N" (N 1-based, as in
/// files).
std::string security_identity_name(const std::string& role, int agent_1based = 0);

/// The files of identity `name` under `dir` (make-credentials.sh's layout).
/// @throws std::runtime_error naming the first file that is missing.
SecurityFiles security_files(const std::string& dir, const std::string& name);

/// Directory holding Cyclone's security plugins (libdds_security_auth.so, _ac, _crypto):
/// $BPE_DDS_SECURITY_LIBDIR, or next to libddsc (Debian: <libdir>/libddsc0debian), or none
/// (then the plugins are loaded by name from the library search path).
std::optional<std::string> security_plugin_dir();

/// Cyclone configuration fragment: <Domain Id="domain"><Security>...</Security></Domain>.
std::string security_config(std::int32_t domain, const SecurityFiles& files);

/// From now on, the DDS domain `domain` of this process is a secure one: open_secure_domain()
/// (called by DdsBus just before it creates its participant) creates it with CYCLONEDDS_URI's
/// configuration plus security_config(), so the participant authenticates, is access controlled
/// and encrypts. Creating the domain only then keeps it from hearing other participants before
/// its own participant exists (Cyclone drops those: "Remote secure participant ... not allowed").
void enable_security(std::int32_t domain, const SecurityFiles& files);

/// True once enable_security() was called in this process.
bool security_enabled();

/// With security enabled for `domain`: creates the secure domain if it is not open yet.
/// Without: does nothing. @throws std::runtime_error when Cyclone refuses the configuration
/// (bad files, missing plugins: Cyclone logs why on stderr).
void open_secure_domain(std::int32_t domain);

/// Deletes the secure domain opened by open_secure_domain (after the last participant on it is
/// gone; an orderly end of the security plugins' threads before the process exits).
void close_secure_domain();

/// The receiving half of "each process writes only its own samples". The permissions let only
/// agent i (and the central estimator) write in P.estimate.i, only the world in P.sensing.*, only
/// sender s in P.status.s; but one reader reads several of those partitions, and a sample's
/// content claims its own agent id. OriginCheck accepts a sensing, estimate or status sample only
/// if the writer it came from (the reader's matched publication, as discovery announced it)
/// writes in exactly one partition, and that partition is the one of the id the sample claims:
/// P.<topic>.<id>. Commands, which every agent writes in P: a command claiming agent j is
/// accepted only from a participant that also has a writer in P.status.j (matched by the
/// receiver's status reader), which only agent j's credentials allow. Truth and clock are bound
/// by their permissions alone (only the world may write them).
class OriginCheck {
 public:
  explicit OriginCheck(std::string run_partition) : partition_(std::move(run_partition)) {}

  /// A sample of `kind` taken by `reader` from writer `publication` claims id `id`.
  /// `status_reader`: the receiver's status reader (0 if none; then no command is accepted).
  /// `record_copy`: the reader reads the lockstep estimate copies, whose writer's partition is
  /// P.record.<id> instead of P.estimate.<id>.
  /// Logs the first refusal per topic (a warning naming the writer's partitions).
  bool accepts(dds_entity_t reader, dds_instance_handle_t publication, TopicKind kind,
               std::int32_t id, dds_entity_t status_reader = 0, bool record_copy = false);

  /// Samples refused so far, per TopicKind.
  const std::array<std::uint64_t, kTopicKinds>& refused() const { return refused_; }

 private:
  struct Writer {
    std::vector<std::string> partitions;
    dds_guid_t participant{};
  };
  /// The writer `publication` matched by `reader` (read once per writer, then cached), or null.
  const Writer* writer(dds_entity_t reader, dds_instance_handle_t publication);
  bool command_from(dds_entity_t status_reader, const Writer& w, std::int32_t id);

  /// Writers by publication handle; bounded (cleared when full: a peer that makes writer after
  /// writer costs lookups, not memory).
  static constexpr std::size_t kMaxWriters = 4096;
  std::string partition_;
  std::map<dds_instance_handle_t, Writer> writers_;
  std::map<std::pair<dds_instance_handle_t, std::int32_t>, bool> commands_ok_;  ///< positives
  std::array<std::uint64_t, kTopicKinds> refused_{};
};

}  // namespace bpe::dds
