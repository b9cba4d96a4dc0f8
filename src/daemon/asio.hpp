#pragma once
// The Boost.Asio headers the daemon uses, included through one place because GCC 12 at -O3
// reports -Wnull-dereference false positives inside Asio's scheduler (inlined thread_info
// access). The warning stays on for everything not inlined from Asio; the pragma is not popped
// because GCC checks it at the inlined statement's location after the header has ended.

#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wnull-dereference"
#endif

#include <boost/asio/io_context.hpp>
#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ip/udp.hpp>
#include <boost/asio/post.hpp>
#include <boost/asio/read.hpp>
#include <boost/asio/signal_set.hpp>
#include <boost/asio/steady_timer.hpp>
#include <boost/asio/write.hpp>
