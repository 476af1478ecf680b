// tsan.hpp: the happens-before edges that Cyclone DDS makes and ThreadSanitizer cannot see.
//
// libddsc is not instrumented, and tests/sanitizers/tsan.supp ignores the calls it makes into libc
// (called_from_lib), its mutexes included. So when our code hands an object to a callback that
// Cyclone runs on one of its threads (a listener), TSan sees no ordering between what we wrote before
// registering it and what the callback reads, and reports a race that is not one: Cyclone takes its
// own locks between dds_set_listener and the call, and dds_set_listener(nullptr) waits for a call in
// progress to end. `release(p)` where one side is done with the object (before the registration, at the
// end of the callback) and `acquire(p)` where the other takes it (first thing in the callback, after
// the listener is removed) state those edges; in other builds they are nothing.
#pragma once

#if defined(__SANITIZE_THREAD__)
extern "C" void __tsan_acquire(void* addr);
extern "C" void __tsan_release(void* addr);
#endif

namespace phm::tsan {

inline void release([[maybe_unused]] void* object) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_release(object);
#endif
}

inline void acquire([[maybe_unused]] void* object) noexcept {
#if defined(__SANITIZE_THREAD__)
  __tsan_acquire(object);
#endif
}

}  // namespace phm::tsan
