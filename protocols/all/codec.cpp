// The .all face of the format-neutral codec interface (protocols/codec.hpp).

#include <memory>
#include <utility>

#include "protocols/all/decoder.hpp"
#include "protocols/all/record_encoder.hpp"
#include "protocols/codec.hpp"

namespace mbemu::protocols {
namespace {

/// A .all recording: every datagram with its 4-byte length, 'I' first and 'i' last.
class AllFileWriter final : public RecordSink {
 public:
  AllFileWriter(std::function<void(std::span<const std::uint8_t>)> out,
                const model::Installation& installation)
      : out_(std::move(out)), encoder_(all::Framing::file, installation) {}
  ~AllFileWriter() override = default;
  AllFileWriter(const AllFileWriter&) = delete;
  AllFileWriter& operator=(const AllFileWriter&) = delete;

  void write(const Record& record) override { encoder_.encode(record, out_); }
  void finish() override { encoder_.finish(out_); }

 private:
  all::RecordEncoder::Emit out_;
  all::RecordEncoder encoder_;
};

bool sniff(std::span<const std::uint8_t> head) noexcept { return all::sniff_recording(head); }

void decode(std::span<const std::uint8_t> bytes,
            const std::function<void(const Decoded&)>& on_datagram) {
  all::decode_recording(bytes, on_datagram);
}

std::unique_ptr<RecordSink> make_writer(std::function<void(std::span<const std::uint8_t>)> out,
                                        const model::Installation& installation) {
  return std::make_unique<AllFileWriter>(std::move(out), installation);
}

}  // namespace

const Codec& all_codec() {
  static const Codec codec{Format::all, ".all", &sniff, &decode, &make_writer, nullptr, ".wcd"};
  return codec;
}

}  // namespace mbemu::protocols
