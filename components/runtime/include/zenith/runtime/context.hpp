// What a component gets from the process that hosts it: the DDS participant, the robot's
// namespace, and the in-process channels it shares with the other components there.
#pragma once

#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <typeindex>

#include "zenith/dds/dds.hpp"
#include "zenith/io/error.hpp"
#include "zenith/runtime/channel.hpp"

namespace zenith::runtime {

// Named channels, one per (name, message type). Components of one container that use the
// same name exchange messages without copies.
class ChannelHub {
 public:
  // The channel called `name`, made on first use. Throws InputError when the name is
  // already used for another message type.
  template <typename T>
  std::shared_ptr<Channel<T>> Get(const std::string& name) {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = slots_.find(name);
    if (it == slots_.end()) {
      it = slots_.emplace(name, Slot{std::type_index(typeid(T)), std::make_shared<Channel<T>>()})
               .first;
    } else if (it->second.type != std::type_index(typeid(T))) {
      throw InputError("channel '" + name + "' carries " + it->second.type.name() + ", not " +
                       typeid(T).name());
    }
    return std::static_pointer_cast<Channel<T>>(it->second.channel);
  }

 private:
  struct Slot {
    std::type_index type;
    std::shared_ptr<void> channel;
  };
  std::mutex mutex_;
  std::map<std::string, Slot> slots_;
};

struct ComponentContext {
  std::shared_ptr<dds::Participant> participant;
  std::string ros_namespace;  // the robot's: rt/<namespace>/...
  std::shared_ptr<ChannelHub> channels = std::make_shared<ChannelHub>();
};

}  // namespace zenith::runtime
