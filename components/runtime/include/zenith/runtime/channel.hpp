// In-process channel: components in one container hand frames to each other without
// copies. A published message is shared (std::shared_ptr<const T>) by every subscriber;
// each subscriber has a bounded queue and, when it falls behind, drops its oldest
// message (and counts it) instead of blocking the publisher.
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

namespace zenith::runtime {

template <typename T>
class Channel {
 public:
  class Subscription {
   public:
    // The next message, or nullopt when none arrives before the timeout.
    std::optional<std::shared_ptr<const T>> Pop(std::chrono::nanoseconds timeout) {
      std::unique_lock<std::mutex> lock(mutex_);
      if (!ready_.wait_for(lock, timeout, [&] { return !queue_.empty(); })) return std::nullopt;
      auto message = std::move(queue_.front());
      queue_.pop_front();
      return message;
    }
    std::uint64_t dropped() const {
      std::lock_guard<std::mutex> lock(mutex_);
      return dropped_;
    }

   private:
    friend class Channel;
    explicit Subscription(std::size_t depth) : depth_(depth) {}
    void Push(const std::shared_ptr<const T>& message) {
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (queue_.size() >= depth_) {
          queue_.pop_front();
          ++dropped_;
        }
        queue_.push_back(message);
      }
      ready_.notify_one();
    }
    const std::size_t depth_;
    mutable std::mutex mutex_;
    std::condition_variable ready_;
    std::deque<std::shared_ptr<const T>> queue_;
    std::uint64_t dropped_ = 0;
  };

  // depth >= 1: messages kept per subscriber.
  std::shared_ptr<Subscription> Subscribe(std::size_t depth = 2) {
    std::shared_ptr<Subscription> s(new Subscription(depth < 1 ? 1 : depth));
    std::lock_guard<std::mutex> lock(mutex_);
    subscribers_.push_back(s);
    return s;
  }

  // Shares the message with every live subscriber; returns how many got it. Subscribers
  // whose handle was released are forgotten.
  int Publish(std::shared_ptr<const T> message) {
    std::vector<std::shared_ptr<Subscription>> live;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      for (auto it = subscribers_.begin(); it != subscribers_.end();) {
        if (auto s = it->lock()) {
          live.push_back(std::move(s));
          ++it;
        } else {
          it = subscribers_.erase(it);
        }
      }
    }
    for (const auto& s : live) s->Push(message);
    return static_cast<int>(live.size());
  }

 private:
  std::mutex mutex_;
  std::vector<std::weak_ptr<Subscription>> subscribers_;
};

}  // namespace zenith::runtime
