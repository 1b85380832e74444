#pragma once
// Move-only RAII owners of Cyclone DDS entities and QoS objects. Destructors never throw: a
// failing dds_delete is logged (spdlog) and otherwise ignored.

#include <dds/dds.h>

#include <string>

namespace bpe::dds {

/// Owns one dds_entity_t (participant, topic, publisher, subscriber, reader, writer, waitset,
/// condition). Deleting an entity deletes its children, so declare parents before children.
class Entity {
 public:
  Entity() = default;
  /// Takes ownership of `handle` (checked: a negative handle throws DdsError with `what`).
  Entity(dds_entity_t handle, std::string what);
  ~Entity() noexcept;
  Entity(Entity&& other) noexcept;
  Entity& operator=(Entity&& other) noexcept;
  Entity(const Entity&) = delete;
  Entity& operator=(const Entity&) = delete;

  dds_entity_t get() const { return handle_; }
  explicit operator bool() const { return handle_ > 0; }
  /// Deletes the entity now (logged on failure).
  void reset() noexcept;

 private:
  dds_entity_t handle_ = 0;
  std::string what_;
};

/// Owns a dds_qos_t.
class Qos {
 public:
  Qos();
  ~Qos() noexcept;
  Qos(Qos&& other) noexcept;
  Qos& operator=(Qos&& other) noexcept;
  Qos(const Qos&) = delete;
  Qos& operator=(const Qos&) = delete;

  dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_ = nullptr;
};

}  // namespace bpe::dds
