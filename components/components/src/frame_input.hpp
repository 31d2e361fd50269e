// Frames for a component, from the in-process channel of a CameraComponent in the same
// container (no copies) or from the Image topic of one in another process.
#pragma once

#include <chrono>
#include <functional>
#include <memory>
#include <optional>
#include <string>

#include "zenith/camera/frame_source.hpp"
#include "zenith/messages/messages.hpp"
#include "zenith/messages/topics.hpp"
#include "zenith/runtime/component.hpp"

namespace zenith::components {

class FrameInput {
 public:
  // kind: "channel" (channel_name) or "dds" (rt/<ns>/zenith/image), as the components'
  // parameter `frames` allows.
  FrameInput(const runtime::Component& component, const std::string& kind,
             const std::string& channel_name, std::size_t depth) {
    if (kind == "channel") {
      channel_ = component.context().channels->Get<camera::Frame>(channel_name)->Subscribe(depth);
    } else {
      images_.emplace(
          component.participant(),
          dds::RosTopicName(component.context().ros_namespace, messages::topics::kImage),
          dds::QosProfile::kImage);
    }
  }

  // Frames that arrived faster than they were taken and were dropped (oldest first).
  std::uint64_t dropped() const { return channel_ ? channel_->dropped() : 0; }

  // The next frame, or null when none arrives within `timeout`. A malformed Image sample
  // is passed to `on_error` and skipped.
  std::shared_ptr<const camera::Frame> Next(
      std::chrono::milliseconds timeout, const std::function<void(const std::string&)>& on_error) {
    if (channel_) {
      auto frame = channel_->Pop(timeout);
      return frame ? *frame : nullptr;
    }
    std::shared_ptr<camera::Frame> frame;
    if (!images_->Wait(timeout)) return frame;
    images_->TakeEach([&](const zenith_msgs_msg_dds__Image_& m, const dds_sample_info_t&) {
      try {
        auto f = std::make_shared<camera::Frame>();
        f->image = messages::ParseImage(m);
        f->sequence = m.sequence_number;
        f->device_time_ns = m.device_time_ns;
        f->host_time_ns = messages::FromStamp(m.header.stamp);
        f->origin = images_->topic_name();
        frame = std::move(f);
      } catch (const InputError& e) {
        on_error(e.what());
      }
    });
    return frame;
  }

 private:
  std::shared_ptr<runtime::Channel<camera::Frame>::Subscription> channel_;
  std::optional<dds::Subscriber<zenith_msgs_msg_dds__Image_>> images_;
};

}  // namespace zenith::components
