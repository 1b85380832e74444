#include "bpe/dds/entity.hpp"

#include <spdlog/spdlog.h>

#include <new>
#include <utility>

#include "bpe/dds/error.hpp"

namespace bpe::dds {

Entity::Entity(dds_entity_t handle, std::string what)
    : handle_(check(handle, what)), what_(std::move(what)) {}

Entity::~Entity() noexcept { reset(); }

Entity::Entity(Entity&& other) noexcept
    : handle_(std::exchange(other.handle_, 0)), what_(std::move(other.what_)) {}

Entity& Entity::operator=(Entity&& other) noexcept {
  if (this != &other) {
    reset();
    handle_ = std::exchange(other.handle_, 0);
    what_ = std::move(other.what_);
  }
  return *this;
}

void Entity::reset() noexcept {
  if (handle_ <= 0) return;
  const dds_return_t rc = dds_delete(handle_);
  // An entity whose parent went first is already gone: not worth a warning.
  if (rc < 0 && rc != DDS_RETCODE_ALREADY_DELETED && rc != DDS_RETCODE_BAD_PARAMETER) {
    try {
      spdlog::warn("dds_delete({}): {}", what_, retcode_text(rc));
    } catch (...) {  // logging must not throw out of a destructor
    }
  }
  handle_ = 0;
}

Qos::Qos() : qos_(dds_create_qos()) {
  if (qos_ == nullptr) throw std::bad_alloc();
}

Qos::~Qos() noexcept {
  if (qos_ != nullptr) dds_delete_qos(qos_);
}

Qos::Qos(Qos&& other) noexcept : qos_(std::exchange(other.qos_, nullptr)) {}

Qos& Qos::operator=(Qos&& other) noexcept {
  if (this != &other) {
    if (qos_ != nullptr) dds_delete_qos(qos_);
    qos_ = std::exchange(other.qos_, nullptr);
  }
  return *this;
}

}  // namespace bpe::dds
