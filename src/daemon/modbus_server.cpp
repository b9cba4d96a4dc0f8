#include "src/daemon/modbus_server.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <span>

#include <modbus.h>

#include "src/daemon/log.hpp"
#include "src/model/config_error.hpp"

namespace mbemu::daemon {

namespace asio = boost::asio;
using asio::ip::tcp;

namespace {
constexpr std::size_t kMbapBytes = 7;    // transaction, protocol, length, unit id
constexpr std::size_t kMaxAduBytes = 260;
}  // namespace

struct ModbusServer::Lib {
  modbus_t* ctx = nullptr;
  modbus_mapping_t* map = nullptr;
  ~Lib() {
    if (map != nullptr) modbus_mapping_free(map);
    if (ctx != nullptr) modbus_free(ctx);
  }
};

class ModbusServer::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(ModbusServer& server, tcp::socket socket)
      : server_(&server), socket_(std::move(socket)), watchdog_(socket_.get_executor()) {}

  void start() {
    arm_watchdog();
    read_header();
  }
  void close() noexcept {
    boost::system::error_code ignored;
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    watchdog_.cancel();
    server_ = nullptr;
  }
  [[nodiscard]] int native_handle() { return socket_.native_handle(); }

 private:
  void arm_watchdog() {
    if (server_ == nullptr) return;
    watchdog_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
        std::chrono::duration<double>(server_->idle_timeout_s_)));
    watchdog_.async_wait([self = shared_from_this()](const boost::system::error_code& ec) {
      if (ec || self->server_ == nullptr) return;
      ++self->server_->counters_.idle_timeouts;
      self->finish();
    });
  }
  void read_header() {
    asio::async_read(socket_, asio::buffer(buf_.data(), kMbapBytes),
                     [self = shared_from_this()](const boost::system::error_code& ec, std::size_t) {
                       self->on_header(ec);
                     });
  }
  void on_header(const boost::system::error_code& ec) {
    if (ec || server_ == nullptr) return finish();
    const unsigned protocol = (buf_[2] << 8U) | buf_[3];
    const unsigned length = (buf_[4] << 8U) | buf_[5];  // unit id + PDU
    if (protocol != 0 || length < 2 || kMbapBytes - 1 + length > kMaxAduBytes) {
      ++server_->counters_.bad_frames;
      MBEMU_LOG(LogLevel::debug, "modbus: not a Modbus TCP frame (protocol " << protocol
                                     << ", length " << length << "): closing the connection");
      return finish();
    }
    body_ = length - 1;
    asio::async_read(socket_, asio::buffer(buf_.data() + kMbapBytes, body_),
                     [self = shared_from_this()](const boost::system::error_code& e, std::size_t) {
                       self->on_body(e);
                     });
  }
  void on_body(const boost::system::error_code& ec) {
    if (ec || server_ == nullptr) return finish();
    if (!server_->handle(*this, buf_.data(), kMbapBytes + body_)) return finish();
    arm_watchdog();
    read_header();
  }
  void finish() noexcept {
    if (server_ == nullptr) return;
    ModbusServer* s = server_;
    close();
    s->sessions_.remove(shared_from_this());
  }

  ModbusServer* server_;
  tcp::socket socket_;
  asio::steady_timer watchdog_;
  std::array<std::uint8_t, kMaxAduBytes> buf_{};
  std::size_t body_ = 0;
};

ModbusServer::ModbusServer(asio::io_context& io, const ModbusConfig& config, Hooks hooks,
                           const std::string& config_file)
    : io_(io), acceptor_(io), accept_timer_(io), hooks_(std::move(hooks)), max_clients_(config.max_clients),
      lib_(std::make_unique<Lib>()) {
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(config.bind.address, ec);
  if (ec)
    throw model::ConfigError(config_file, 0, "modbus.bind_address",
                             "'" + config.bind.address + "' is not an IP address");
  const tcp::endpoint ep(address, config.bind.port);
  acceptor_.open(ep.protocol(), ec);
  if (!ec) acceptor_.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor_.bind(ep, ec);
  if (!ec) acceptor_.listen(asio::socket_base::max_listen_connections, ec);
  if (ec)
    throw model::ConfigError(config_file, 0, "modbus.bind_address",
                             "cannot listen on " + config.bind.address + ":" +
                                 std::to_string(config.bind.port) + ": " + ec.message());
  port_ = acceptor_.local_endpoint().port();
  // The libmodbus context is used only to build replies; its socket is set per request.
  lib_->ctx = modbus_new_tcp("127.0.0.1", port_);
  lib_->map = modbus_mapping_new(reg::kCoilCount, 0, reg::kHoldCount, reg::kInCount);
  if (lib_->ctx == nullptr || lib_->map == nullptr)
    throw model::ConfigError(config_file, 0, "modbus", "libmodbus could not allocate its context");
  accept();
}

ModbusServer::~ModbusServer() { close(); }

std::size_t ModbusServer::clients() const noexcept { return sessions_.size(); }

void ModbusServer::close() noexcept {
  boost::system::error_code ignored;
  acceptor_.close(ignored);
  accept_timer_.cancel();
  for (auto& s : sessions_) s->close();
  sessions_.clear();
}

void ModbusServer::accept() {
  acceptor_.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !acceptor_.is_open()) return;
    if (ec) return retry_accept_later(ec);
    if (accept_backoff_s_ > 0.0) {
      MBEMU_LOG(LogLevel::info, "modbus: accepting again after " << counters_.accept_errors
                                    << " accept errors in all");
      accept_backoff_s_ = 0.0;
    }
    if (static_cast<int>(sessions_.size()) >= max_clients_) {
      ++counters_.clients_refused;
      boost::system::error_code ignored;
      socket.close(ignored);
    } else {
      ++counters_.clients_accepted;
      boost::system::error_code ignored;
      socket.set_option(tcp::no_delay(true), ignored);
      auto s = std::make_shared<Session>(*this, std::move(socket));
      sessions_.push_back(s);
      s->start();
    }
    accept();
  });
}

void ModbusServer::retry_accept_later(const boost::system::error_code& ec) {
  // Out of descriptors (EMFILE, ENFILE) or buffers: accepting again at once would fail again at
  // once and spin the io thread, so wait, longer each time, while other work goes on.
  ++counters_.accept_errors;
  if (accept_backoff_s_ <= 0.0) {
    accept_backoff_s_ = accept_backoff_first_s_;
    MBEMU_LOG(LogLevel::warning, "modbus: accept failed (" << ec.message() << "); retrying every "
                                     << accept_backoff_first_s_ << " .. " << accept_backoff_max_s_
                                     << " s until it succeeds");
  } else {
    accept_backoff_s_ = std::min(2.0 * accept_backoff_s_, accept_backoff_max_s_);
  }
  accept_timer_.expires_after(std::chrono::duration_cast<std::chrono::steady_clock::duration>(
      std::chrono::duration<double>(accept_backoff_s_)));
  accept_timer_.async_wait([this](const boost::system::error_code& e) {
    if (e || !acceptor_.is_open()) return;
    accept();
  });
}

int ModbusServer::refuse(const std::uint8_t* adu, RequestCheck check) {
  const std::uint8_t fc = adu[kMbapBytes];
  ++counters_.exceptions;
  ++(is_write_function(fc) ? counters_.writes_refused : counters_.reads_refused);
  switch (check) {
    case RequestCheck::unknown_function: ++counters_.refused_function; break;
    case RequestCheck::bad_address: ++counters_.refused_address; break;
    case RequestCheck::bad_quantity: ++counters_.refused_quantity; break;
    case RequestCheck::bad_value: ++counters_.refused_value; break;
    case RequestCheck::malformed: ++counters_.refused_malformed; break;
    case RequestCheck::read:
    case RequestCheck::write: break;  // never refused (see handle)
  }
  const unsigned code = exception_code(check);
  MBEMU_LOG(LogLevel::debug, "modbus: request refused (function " << int{fc} << ", exception "
                                                                   << code << ")");
  // Frames the exception from the MBAP header and function code only and sends it: unlike
  // modbus_reply's exception paths, no sleep for the response timeout and no flush.
  return modbus_reply_exception(lib_->ctx, adu, code);
}

bool ModbusServer::handle(Session& session, const std::uint8_t* adu, std::size_t size) {
  ++counters_.requests;
  const std::span<const std::uint8_t> pdu(adu + kMbapBytes, size - kMbapBytes);
  const RequestCheck check = check_request(pdu);
  modbus_set_socket(lib_->ctx, session.native_handle());
  int sent = 0;
  if (check != RequestCheck::read && check != RequestCheck::write) {
    sent = refuse(adu, check);
  } else {
    modbus_mapping_t* m = lib_->map;
    const std::span<std::uint8_t> coils(m->tab_bits, reg::kCoilCount);
    const std::span<std::uint16_t> holding(m->tab_registers, reg::kHoldCount);
    const std::span<std::uint16_t> input(m->tab_input_registers, reg::kInCount);
    const ControlState before = hooks_.controls ? hooks_.controls() : ControlState{};
    encode_controls(before, coils, holding);
    if (hooks_.status) encode_status(hooks_.status(), input);
    if (check == RequestCheck::write) {
      // Applied before the reply, so a client that has its acknowledgement sees it in force.
      apply_write(pdu, coils, holding);
      ++counters_.writes_applied;
      if (coils[reg::kCoilResetCounters] != 0 && hooks_.reset_counters) hooks_.reset_counters();
      ControlState after = before;
      decode_controls(coils, holding, after);
      if (hooks_.apply) hooks_.apply(after);
    }
    // A checked request: libmodbus answers it from the mapping without an exception path.
    sent = modbus_reply(lib_->ctx, adu, static_cast<int>(size), m);
    coils[reg::kCoilResetCounters] = 0;
  }
  modbus_set_socket(lib_->ctx, -1);
  if (sent < 0) {
    ++counters_.send_errors;
    return false;
  }
  return true;
}

}  // namespace mbemu::daemon
