#pragma once
// The .kmall recording writer of a chosen format revision (kmall_codec().make_writer writes the
// default revision). Not thread safe, like every RecordSink.

#include <functional>
#include <memory>
#include <span>

#include "protocols/codec.hpp"
#include "protocols/kmall/format.hpp"
#include "src/model/installation.hpp"

namespace mbemu::protocols::kmall {

/// A .kmall writer as kmall_codec().make_writer, writing #MRZ and #IIP of `revision`.
[[nodiscard]] std::unique_ptr<RecordSink> make_file_writer(
    std::function<void(std::span<const std::uint8_t>)> out, const model::Installation& installation,
    Revision revision);

}  // namespace mbemu::protocols::kmall
