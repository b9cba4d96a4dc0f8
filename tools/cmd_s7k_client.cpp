// mbemu s7k-client: a Teledyne 7k TCP client, as a survey acquisition program connects to a
// sonar: subscribes (7500 command 1051) to a list of record types and reads what the server
// publishes, reassembling the network packets, for a given time or until SIGINT/SIGTERM. A lost
// connection is counted and made again after 1 s. Prints one summary: records per type, the
// 7501/7502 answers, and the reassembler's counts of bad frames, broken records and skipped bytes.
// --request-out FILE writes the subscription request (network frames included) and exits; the
// soak tool mutates it into bad 7k frames.
// Exit 0 when records arrived and no record was broken, 1 otherwise, 2 on bad usage.

// GCC 12 at -O3 reports -Wnull-dereference false positives inside Asio's scheduler (inlined
// into this file); the warning stays on everywhere else.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <csignal>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <boost/asio/connect.hpp>
#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>

#include "protocols/s7k/frame.hpp"
#include "protocols/s7k/records.hpp"
#include "tools/cli.hpp"

namespace mbemu::tools {
namespace {

namespace asio = boost::asio;
namespace s7k = protocols::s7k;
using asio::ip::tcp;

std::vector<std::uint32_t> parse_types(const std::string& list) {
  std::vector<std::uint32_t> types;
  std::size_t at = 0;
  while (at <= list.size()) {
    const std::size_t comma = std::min(list.find(',', at), list.size());
    const std::string item = list.substr(at, comma - at);
    char* end = nullptr;
    const unsigned long t = std::strtoul(item.c_str(), &end, 10);
    if (item.empty() || end != item.c_str() + item.size() || t == 0 || t > 65535)
      throw UsageError("--subscribe: '" + item + "' is not a record type");
    types.push_back(static_cast<std::uint32_t>(t));
    at = comma + 1;
  }
  return types;
}

/// The 1051 subscription to `types` as network packets, ready to write to the socket.
std::vector<std::uint8_t> subscription(const std::vector<std::uint32_t>& types) {
  s7k::RemoteControl rc;
  rc.command_id = s7k::kRcSubscribe;
  rc.ticket = 1;
  rc.record_types = types;
  std::vector<std::uint8_t> record;
  std::vector<std::uint8_t> packets;
  s7k::encode_remote_control(record, rc, s7k::Source{});
  (void)s7k::fragment(record, 1, s7k::Addressing{}, packets);
  return packets;
}

class Client {
 public:
  Client(asio::io_context& io, tcp::endpoint server, std::vector<std::uint8_t> request)
      : io_(io), server_(server), request_(std::move(request)), socket_(io), retry_(io),
        reassembler_([this](const s7k::NetworkFrame&, std::span<const std::uint8_t> rec) {
          s7k::RecordView v;
          if (s7k::parse_record(rec, 0, v) == protocols::DecodeStatus::ok)
            ++by_type_[v.frame.record_type];
          else
            ++unparsed_;
        }) {}

  void start() { connect(); }
  void stop() {
    stopped_ = true;
    boost::system::error_code ignored;
    retry_.cancel();
    socket_.close(ignored);
  }
  /// The summary; true when records arrived and none was broken.
  bool report(std::ostream& os) const {
    const auto& c = reassembler_.counters();
    std::uint64_t records = 0;
    os << "s7k-client: connections " << connections_ << ", lost " << lost_ << "\n";
    os << "s7k-client: records by type:";
    for (const auto& [type, n] : by_type_) {
      os << ' ' << type << '=' << n;
      records += n;
    }
    os << "\ns7k-client: records " << records << ", unparsed " << unparsed_ << ", bad_frames "
       << c.bad_frames << ", sequence_errors " << c.sequence_errors << ", resync_bytes "
       << c.resync_bytes << ", oversize " << c.oversize << ", bytes " << bytes_ << "\n";
    return records > 0 && unparsed_ == 0 && c.sequence_errors == 0 && c.bad_frames == 0 &&
           c.oversize == 0;
  }

 private:
  void connect() {
    if (stopped_) return;
    socket_.async_connect(server_, [this](const boost::system::error_code& ec) {
      if (stopped_) return;
      if (ec) return retry_later();
      ++connections_;
      reassembler_.reset();
      asio::write(socket_, asio::buffer(request_));
      read();
    });
  }
  void retry_later() {
    boost::system::error_code ignored;
    socket_.close(ignored);
    retry_.expires_after(std::chrono::seconds(1));
    retry_.async_wait([this](const boost::system::error_code& ec) {
      if (!ec) connect();
    });
  }
  void read() {
    socket_.async_read_some(asio::buffer(buf_), [this](const boost::system::error_code& ec,
                                                       std::size_t n) {
      if (stopped_) return;
      if (ec) {
        ++lost_;
        return retry_later();
      }
      bytes_ += n;
      reassembler_.feed_stream(std::span<const std::uint8_t>(buf_.data(), n));
      read();
    });
  }

  asio::io_context& io_;
  tcp::endpoint server_;
  std::vector<std::uint8_t> request_;
  tcp::socket socket_;
  asio::steady_timer retry_;
  s7k::Reassembler reassembler_;
  std::array<std::uint8_t, 1 << 16> buf_{};
  std::map<std::uint32_t, std::uint64_t> by_type_;
  std::uint64_t unparsed_ = 0;
  std::uint64_t bytes_ = 0;
  std::uint64_t connections_ = 0;
  std::uint64_t lost_ = 0;
  bool stopped_ = false;
};

int run_s7k_client(const Args& args) {
  const auto types = parse_types(args.get_or("subscribe", "7000,7004,7027,1003,1015,1016,7610"));
  const std::vector<std::uint8_t> request = subscription(types);
  if (auto out = args.get("request-out")) {
    std::ofstream f(*out, std::ios::binary);
    f.write(reinterpret_cast<const char*>(request.data()), static_cast<std::streamsize>(request.size()));
    if (!f) throw std::runtime_error("cannot write " + *out);
    return 0;
  }
  const long port = args.integer_or("port", 7000);
  if (port <= 0 || port > 65535) throw UsageError("--port: must be 1..65535");
  const double duration_s = args.number_or("duration-s", 0.0);
  if (duration_s < 0.0) throw UsageError("--duration-s must be >= 0");
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(args.get_or("host", "127.0.0.1"), ec);
  if (ec) throw UsageError("--host: not a numeric IP address");

  asio::io_context io;
  Client client(io, tcp::endpoint(address, static_cast<std::uint16_t>(port)), request);
  asio::signal_set signals(io, SIGINT, SIGTERM);
  asio::steady_timer deadline(io);
  const auto stop = [&] {
    client.stop();
    signals.cancel();
    deadline.cancel();
  };
  signals.async_wait([&](const boost::system::error_code& e, int) {
    if (!e) stop();
  });
  if (duration_s > 0.0) {
    deadline.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(duration_s)));
    deadline.async_wait([&](const boost::system::error_code& e) {
      if (!e) stop();
    });
  }
  client.start();
  io.run();
  return client.report(std::cout) ? 0 : 1;
}

const Registrar kS7kClient{Command{
    "s7k-client",
    "a 7k TCP client: subscribe to record types, read and reassemble, print what arrived",
    "",
    {
        {"port", "PORT", "the 7k server's port, default 7000"},
        {"host", "ADDR", "the server's address, default 127.0.0.1"},
        {"subscribe", "T,T...", "record types, default 7000,7004,7027,1003,1015,1016,7610"},
        {"duration-s", "S", "stop after S seconds (default: at SIGINT/SIGTERM)"},
        {"request-out", "FILE", "write the subscription request (network frames) to FILE and exit"},
    },
    run_s7k_client}};

}  // namespace
}  // namespace mbemu::tools
