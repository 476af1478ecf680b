// shutdown_signals_test.cpp: ShutdownSignals and the ServiceRuntime's subscription to it.
//
// Each test runs in a death-test child (threadsafe style: a fresh process running only that test), so
// that the ShutdownSignals is created before any other thread of the process and a signal sent to the
// process can only reach its signal thread.
#include "phm/common/service.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <string>
#include <thread>

namespace phm {
namespace {

using namespace std::chrono_literals;

std::string loopback() { return std::string("file://") + PHM_DDS_CONFIG; }

bool wait_received(const service::ShutdownSignals& s) {
  const auto deadline = std::chrono::steady_clock::now() + 5s;
  while (!s.received()) {
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::yield();
  }
  return true;
}

// A signal that arrives while the subscription is being made is delivered once, with its number: the
// signal thread records it and calls back under one lock, and the subscription delivers only what the
// thread has not. Subscribing right when the thread has seen the signal is the race in which the
// callback used to run twice, once with signal 0; it is made here a few thousand times.
TEST(ShutdownSignalsDeathTest, ASignalRacingTheSubscriptionIsDeliveredExactlyOnce) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        int doubles = 0;
        int wrong = 0;
        int missed = 0;
        for (int round = 0; round < 3000; ++round) {
          service::ShutdownSignals signals;
          std::atomic<int> calls{0};
          std::atomic<int> bad_signal{0};
          ::kill(::getpid(), SIGTERM);
          if (!wait_received(signals)) std::exit(3);
          {
            auto subscription = signals.on_signal([&](int sig) {
              ++calls;
              if (sig != SIGTERM) ++bad_signal;
            });
            std::this_thread::sleep_for(300us);  // the signal thread ends its delivery meanwhile
          }
          doubles += calls.load() > 1;
          missed += calls.load() == 0;
          wrong += bad_signal.load() > 0;
        }
        std::fprintf(stderr, "doubles %d, wrong signal %d, missed %d\n", doubles, wrong, missed);
        std::exit(doubles == 0 && wrong == 0 && missed == 0 ? 0 : 1);
      },
      ::testing::ExitedWithCode(0), "doubles 0, wrong signal 0, missed 0");
}

// A subscription that has ended is never called, and the signal it did not see goes to the next one.
TEST(ShutdownSignalsDeathTest, AnEndedSubscriptionIsNotCalledAndTheNextOneGetsTheSignal) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        service::ShutdownSignals signals;
        std::atomic<int> first{0};
        std::atomic<int> second{0};
        {
          auto s = signals.on_signal([&](int) { ++first; });
        }
        ::kill(::getpid(), SIGINT);
        if (!wait_received(signals)) std::exit(3);
        std::this_thread::sleep_for(50ms);
        auto s = signals.on_signal([&](int sig) { second += sig == SIGINT; });
        std::fprintf(stderr, "first %d, second %d\n", first.load(), second.load());
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "first 0, second 1");
}

// SIGUSR1 and SIGUSR2 are not stop signals: ignored, and a SIGTERM afterwards is still delivered.
TEST(ShutdownSignalsDeathTest, UserSignalsAreIgnoredAndShutdownStillWorks) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        service::ShutdownSignals signals;
        std::atomic<int> got{0};
        auto s = signals.on_signal([&](int sig) { got = sig; });
        ::kill(::getpid(), SIGUSR1);
        ::kill(::getpid(), SIGUSR2);
        std::this_thread::sleep_for(100ms);
        const bool stopped_early = signals.received();
        ::kill(::getpid(), SIGTERM);
        if (!wait_received(signals)) std::exit(3);
        std::this_thread::sleep_for(20ms);
        std::fprintf(stderr, "early %d, got %d\n", stopped_early ? 1 : 0, got.load());
        std::exit(0);
      },
      ::testing::ExitedWithCode(0), "early 0, got " + std::to_string(SIGTERM));
}

// A ServiceRuntime whose constructor throws after it has subscribed (here: an instance name too long
// for the bus) leaves no callback behind: a later SIGTERM finds no runtime to call.
TEST(ServiceRuntimeDeathTest, AConstructorThatThrowsLeavesNoCallbackBehind) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(
      {
        service::setup_logging("phm-test", "info");
        service::ShutdownSignals signals;
        service::CommonOptions o;
        o.domain = 227;  // this test's own domain
        o.dds_config = loopback();
        o.instance = std::string(80, 'i');
        bool threw = false;
        try {
          service::ServiceRuntime rt("phm-test", o, signals);
        } catch (const service::ConfigError&) {
          threw = true;
        }
        ::kill(::getpid(), SIGTERM);
        if (!wait_received(signals)) std::exit(3);
        std::this_thread::sleep_for(100ms);
        std::fprintf(stderr, "threw %d\n", threw ? 1 : 0);
        std::exit(0);
      },
      ::testing::ExitedWithCode(0),
      ::testing::AllOf(::testing::HasSubstr("threw 1"), ::testing::Not(::testing::HasSubstr("shutting down"))));
}

}  // namespace
}  // namespace phm
