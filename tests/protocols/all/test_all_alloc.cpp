// Steady state of the .all output does not allocate: after the first ping (buffers grown), further
// pings through the RecordEncoder and the UDP sender make no heap allocation. Counted with a
// replacement of the global operator new in this test executable.

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"  // Asio scheduler false positive (GCC 12)
#endif

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

#include "protocols/all/record_encoder.hpp"
#include "protocols/all/udp_sender.hpp"
#include "tests/protocols/all/util.hpp"

namespace {
std::atomic<std::size_t> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return std::malloc(n == 0 ? 1 : n);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept { return ::operator new(n, t); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

using namespace mbemu;

TEST_CASE("Encoding pings after the first allocates nothing", "[protocol]") {
  protocols::all::RecordEncoder enc(protocols::all::Framing::file, model::Installation{});
  std::size_t bytes = 0;
  const protocols::all::RecordEncoder::Emit emit = [&](std::span<const std::uint8_t> d) {
    bytes += d.size();
  };
  protocols::Record record{test::all::make_ping(512)};
  enc.encode(record, emit);  // first ping: writes I and R, grows what needs growing
  auto& ping = std::get<model::Ping>(record);
  // The counter sees heap allocations of this executable.
  const std::size_t probe = g_allocations.load();
  ::operator delete(::operator new(16));  // a direct call: not elided like a new-expression
  const bool counter_works = g_allocations.load() == probe + 1;
  const std::size_t before = g_allocations.load();
  for (int i = 0; i < 20; ++i) {
    ping.t_utc_ns += 100'000'000;
    ping.ping_counter += 1;
    enc.encode(record, emit);
  }
  const std::size_t after = g_allocations.load();
  CHECK(counter_works);
  CHECK(after == before);
  CHECK(bytes > 20u * 512u * 36u);  // X (20 B) and N (16 B) per beam at least
}

TEST_CASE("Sending pings on UDP after the first allocates nothing", "[protocol]") {
  boost::asio::io_context io;
  boost::asio::ip::udp::socket rx(
      io, boost::asio::ip::udp::endpoint(boost::asio::ip::make_address("127.0.0.1"), 0));
  protocols::all::UdpSender tx(io, "127.0.0.1", rx.local_endpoint().port());
  protocols::Record record{test::all::make_ping(256)};
  tx.send(record);
  auto& ping = std::get<model::Ping>(record);
  const std::size_t before = g_allocations.load();
  for (int i = 0; i < 10; ++i) {
    ping.t_utc_ns += 100'000'000;
    tx.send(record);
  }
  const std::size_t after = g_allocations.load();
  CHECK(after == before);
  CHECK(tx.stats().datagrams_sent + tx.stats().datagrams_dropped >= 11u * 4u);
}
