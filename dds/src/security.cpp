#include "bpe/dds/security.hpp"

#include <dds/dds.h>
#include <dlfcn.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iterator>
#include <stdexcept>

#include "bpe/core/markup.hpp"

namespace bpe::dds {
namespace {

namespace fs = std::filesystem;

struct SecureDomain {
  std::int32_t id = -1;
  std::string config;
  dds_entity_t handle = 0;  ///< 0: not open
};
std::optional<SecureDomain> g_secure;

std::string plugin(const std::optional<std::string>& dir, const std::string& name) {
  if (!dir) return name;  // dlopen by name: lib<name>.so on the library search path
  return (fs::path(*dir) / ("lib" + name + ".so")).string();
}

}  // namespace

std::string security_identity_name(const std::string& role, int agent_1based) {
  if (role == "world" || role == "monitor" || role == "record") return role;
  return "agent-" + std::to_string(agent_1based);
}

SecurityFiles security_files(const std::string& dir, const std::string& name) {
  const fs::path d = fs::absolute(dir);
  SecurityFiles f;
  f.identity_ca = (d / "ca_cert.pem").string();
  f.permissions_ca = f.identity_ca;
  f.governance = (d / "governance.p7s").string();
  f.certificate = (d / name / "cert.pem").string();
  f.private_key = (d / name / "key.pem").string();
  f.permissions = (d / name / "permissions.p7s").string();
  for (const std::string* p :
       {&f.identity_ca, &f.governance, &f.certificate, &f.private_key, &f.permissions}) {
    std::error_code ec;
    if (!fs::is_regular_file(*p, ec)) {
      throw std::runtime_error("--secure: no " + *p + " (credentials of '" + name +
                               "'; make them with deploy/security/make-credentials.sh)");
    }
  }
  return f;
}

std::optional<std::string> security_plugin_dir() {
  auto has = [](const fs::path& d) {
    std::error_code ec;
    return fs::is_regular_file(d / "libdds_security_auth.so", ec) &&
           fs::is_regular_file(d / "libdds_security_ac.so", ec) &&
           fs::is_regular_file(d / "libdds_security_crypto.so", ec);
  };
  if (const char* env = std::getenv("BPE_DDS_SECURITY_LIBDIR"); env != nullptr && *env != '\0') {
    return std::string(env);
  }
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&dds_create_participant), &info) != 0 &&
      info.dli_fname != nullptr) {
    const fs::path lib_dir = fs::path(info.dli_fname).parent_path();
    for (const fs::path& d : {lib_dir / "libddsc0debian", lib_dir}) {
      if (has(d)) return d.string();
    }
  }
  return std::nullopt;
}

std::string security_config(std::int32_t domain, const SecurityFiles& f) {
  const std::optional<std::string> dir = security_plugin_dir();
  auto lib = [&](const std::string& name, const std::string& init, const std::string& fini) {
    return "<Library path=\"" + markup_escape(plugin(dir, name)) + "\" initFunction=\"" + init +
           "\" finalizeFunction=\"" + fini + "\"/>";
  };
  auto file = [](const std::string& p) { return markup_escape("file:" + p); };
  return "<Domain Id=\"" + std::to_string(domain) + "\"><Security>" + "<Authentication>" +
         lib("dds_security_auth", "init_authentication", "finalize_authentication") +
         "<IdentityCA>" + file(f.identity_ca) + "</IdentityCA>" + "<IdentityCertificate>" +
         file(f.certificate) + "</IdentityCertificate>" + "<PrivateKey>" + file(f.private_key) +
         "</PrivateKey>" + "</Authentication>" + "<AccessControl>" +
         lib("dds_security_ac", "init_access_control", "finalize_access_control") +
         "<PermissionsCA>" + file(f.permissions_ca) + "</PermissionsCA>" + "<Governance>" +
         file(f.governance) + "</Governance>" + "<Permissions>" + file(f.permissions) +
         "</Permissions>" + "</AccessControl>" + "<Cryptographic>" +
         lib("dds_security_crypto", "init_crypto", "finalize_crypto") + "</Cryptographic>" +
         "</Security></Domain>";
}

void enable_security(std::int32_t domain, const SecurityFiles& files) {
  // The network configuration stays CYCLONEDDS_URI's (a list of files and fragments).
  SecureDomain d;
  d.id = domain;
  if (const char* uri = std::getenv("CYCLONEDDS_URI"); uri != nullptr && *uri != '\0') {
    d.config = std::string(uri) + ",";
  }
  d.config += security_config(domain, files);
  g_secure = std::move(d);
}

bool security_enabled() { return g_secure.has_value(); }

void open_secure_domain(std::int32_t domain) {
  if (!g_secure || g_secure->handle > 0) return;
  if (domain != g_secure->id) {
    throw std::runtime_error("--secure: credentials set up for DDS domain " +
                             std::to_string(g_secure->id) + ", not " + std::to_string(domain));
  }
  const dds_entity_t d = dds_create_domain(domain, g_secure->config.c_str());
  if (d < 0) {
    throw std::runtime_error("--secure: cannot create DDS domain " + std::to_string(domain) +
                             " with the security configuration (" + dds_strretcode(d) +
                             "); Cyclone's messages above say why");
  }
  g_secure->handle = d;
}

void close_secure_domain() {
  if (!g_secure || g_secure->handle <= 0) return;
  dds_delete(g_secure->handle);
  g_secure->handle = 0;
}

const OriginCheck::Writer* OriginCheck::writer(dds_entity_t reader,
                                               dds_instance_handle_t publication) {
  auto it = writers_.find(publication);
  if (it != writers_.end()) return &it->second;
  dds_builtintopic_endpoint_t* ep = dds_get_matched_publication_data(reader, publication);
  if (ep == nullptr) return nullptr;
  Writer w;
  w.participant = ep->participant_key;
  std::uint32_t n = 0;
  char** ps = nullptr;
  if (ep->qos != nullptr && dds_qget_partition(ep->qos, &n, &ps)) {
    for (std::uint32_t k = 0; k < n; ++k) {
      w.partitions.emplace_back(ps[k]);
      dds_free(ps[k]);
    }
    dds_free(ps);
  }
  dds_builtintopic_free_endpoint(ep);
  if (writers_.size() >= kMaxWriters) {
    writers_.clear();
    commands_ok_.clear();
  }
  return &writers_.emplace(publication, std::move(w)).first->second;
}

bool OriginCheck::command_from(dds_entity_t status_reader, const Writer& w, std::int32_t id) {
  if (status_reader <= 0) return false;
  const std::string expected = partition_ + ".status." + std::to_string(id);
  std::array<dds_instance_handle_t, 256> handles{};
  const dds_return_t n =
      dds_get_matched_publications(status_reader, handles.data(), handles.size());
  for (dds_return_t k = 0; k < std::min<dds_return_t>(n, handles.size()); ++k) {
    const Writer* s = writer(status_reader, handles[static_cast<std::size_t>(k)]);
    if (s != nullptr && s->partitions.size() == 1 && s->partitions[0] == expected &&
        std::equal(std::begin(s->participant.v), std::end(s->participant.v),
                   std::begin(w.participant.v))) {
      return true;
    }
  }
  return false;
}

bool OriginCheck::accepts(dds_entity_t reader, dds_instance_handle_t publication, TopicKind kind,
                          std::int32_t id, dds_entity_t status_reader, bool record_copy) {
  const char* what = kind == TopicKind::kSensing    ? "sensing"
                     : kind == TopicKind::kEstimate ? "estimate"
                     : kind == TopicKind::kStatus   ? "status"
                     : kind == TopicKind::kCommand  ? "command"
                                                    : nullptr;
  if (what == nullptr) return true;
  const Writer* w = writer(reader, publication);
  std::string expected;
  if (kind == TopicKind::kCommand) {
    expected = "a participant that writes " + partition_ + ".status." + std::to_string(id);
    if (w != nullptr) {
      const auto key = std::make_pair(publication, id);
      if (commands_ok_.count(key) != 0) return true;
      if (command_from(status_reader, *w, id)) {
        commands_ok_.emplace(key, true);
        return true;
      }
    }
  } else {
    expected = partition_ + "." + (record_copy ? "record" : what) + "." + std::to_string(id);
    if (w != nullptr && w->partitions.size() == 1 && w->partitions[0] == expected) return true;
  }
  if (refused_[static_cast<int>(kind)]++ == 0) {
    std::string got;
    if (w == nullptr) {
      got = "an unknown writer";
    } else {
      for (const std::string& p : w->partitions) got += (got.empty() ? "" : ", ") + p;
      got = "a writer of partition(s) [" + got + "]";
    }
    spdlog::warn(
        "DDS Security: refused a {} sample claiming id {} from {} (only {} may send it; further "
        "refusals of this topic counted, not logged)",
        what, id, got, expected);
  }
  return false;
}

}  // namespace bpe::dds
