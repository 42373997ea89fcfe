// VRPN decoder throughput (issue 4: well over 1000 poses/s needed): poses
// decoded per second from realistic datagrams (as the reference server packs
// them) and from a TCP stream cut into segments, plus the frame conversion.
// Median of 5 runs; prints figures, asserts nothing.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "bench.hpp"
#include "quadtrack/common/clock.hpp"
#include "quadtrack/mocap/frames.hpp"
#include "quadtrack/mocap/vrpn_encoder.hpp"
#include "quadtrack/mocap/vrpn_stream.hpp"

namespace quadtrack::bench {
namespace {

namespace vrpn = mocap::vrpn;

constexpr int kRuns = 5;
constexpr std::size_t kPosesPerRun = 400000;

struct Server {
  vrpn::LinkEncoder encoder;
  std::int32_t drone = 0, pos_quat = 0, velocity = 0, acceleration = 0;
  Server() {
    encoder.add_sender(vrpn::kControlSender);
    drone = *encoder.add_sender("drone1");
    pos_quat = *encoder.add_type(vrpn::kPosQuatType);
    velocity = *encoder.add_type(vrpn::kVelocityType);
    acceleration = *encoder.add_type(vrpn::kAccelerationType);
  }
  std::vector<std::uint8_t> descriptions() {
    std::vector<std::uint8_t> buffer(4096);
    vrpn::MessageWriter writer(buffer);
    encoder.write_descriptions(writer, {});
    buffer.resize(writer.size());
    return buffer;
  }
  // One main-loop pass: `sensors` Pos_Quat reports (+ velocity and acceleration).
  void pass(vrpn::MessageWriter& writer, vrpn::Channel channel, int sensors, bool derivatives,
            std::uint32_t k) {
    const vrpn::TimeValue t{1797149248u + k / 100, (k % 100) * 10000};
    for (int s = 0; s < sensors; ++s) {
      const double yaw = 0.0025 * k;
      encoder.write_pos_quat(
          writer, channel, t, drone, pos_quat,
          {s, {0.002 * k, 0.5 * s, 1.5}, {0, 0, std::sin(yaw / 2), std::cos(yaw / 2)}});
      if (derivatives) {
        encoder.write_velocity(writer, channel, t, drone, velocity,
                               {s, {0.2, 0, 0}, {0, 0, 0.00125, 1}, 0.01});
        encoder.write_acceleration(writer, channel, t, drone, acceleration,
                                   {s, {}, {0, 0, 0, 1}, 0.01});
      }
    }
  }
};

void describe(vrpn::LinkDecoder& decoder, Server& server) {
  const auto bytes = server.descriptions();
  vrpn::DatagramReader reader(decoder, bytes);
  vrpn::Decoded m;
  while (reader.next(m) != vrpn::ReadStatus::kEnd) {
  }
}

double median(std::vector<double> values) {
  std::sort(values.begin(), values.end());
  return values[values.size() / 2];
}

void print(std::ostream& out, const char* what, std::size_t bytes_per_pose, double poses_per_s) {
  char line[160];
  std::snprintf(line, sizeof line, "%-44s %6zu B/pose %12.0f poses/s %8.1f ns/pose\n", what,
                bytes_per_pose, poses_per_s, 1e9 / poses_per_s);
  out << line;
}

// Poses per second decoding `datagram` over and over.
void bench_datagrams(std::ostream& out, const char* what, int sensors, bool derivatives) {
  Server server;
  std::vector<std::uint8_t> buffer(vrpn::kMaxDatagramSize);
  vrpn::MessageWriter writer(buffer);
  server.pass(writer, vrpn::Channel::kUdp, sensors, derivatives, 55);
  const auto datagram = writer.data();
  vrpn::LinkDecoder decoder;
  describe(decoder, server);
  std::vector<double> rates;
  double checksum = 0;
  for (int run = 0; run < kRuns; ++run) {
    std::size_t poses = 0;
    const auto start = Clock::now();
    while (poses < kPosesPerRun) {
      vrpn::DatagramReader reader(decoder, datagram);
      vrpn::Decoded m;
      for (auto s = reader.next(m); s != vrpn::ReadStatus::kEnd; s = reader.next(m)) {
        if (const auto* p = std::get_if<vrpn::PosQuat>(&m.body)) {
          checksum += p->pos[0];
          ++poses;
        }
      }
    }
    rates.push_back(static_cast<double>(poses) /
                    std::chrono::duration<double>(Clock::now() - start).count());
  }
  print(out, what, datagram.size() / static_cast<std::size_t>(sensors), median(rates));
  if (checksum == 0) out << "(checksum 0)\n";
}

// Poses per second through the StreamReader, the stream cut into `segment` bytes.
void bench_stream(std::ostream& out, const char* what, std::size_t segment) {
  Server server;
  std::vector<std::uint8_t> stream;
  const auto cookie = vrpn::make_cookie();
  stream.insert(stream.end(), cookie.begin(), cookie.end());
  const auto names = server.descriptions();
  stream.insert(stream.end(), names.begin(), names.end());
  constexpr std::uint32_t kPasses = 20000;
  std::vector<std::uint8_t> buffer(vrpn::kMaxDatagramSize);
  for (std::uint32_t k = 0; k < kPasses; ++k) {
    vrpn::MessageWriter writer(buffer);
    server.pass(writer, vrpn::Channel::kTcp, 1, true, k);
    stream.insert(stream.end(), writer.data().begin(), writer.data().end());
  }
  std::vector<double> rates;
  vrpn::LinkDecoder decoder;
  vrpn::StreamReader reader(decoder);
  for (int run = 0; run < kRuns; ++run) {
    std::size_t poses = 0;
    const auto start = Clock::now();
    while (poses < kPosesPerRun) {
      decoder.reset();
      reader.reset();
      std::span<const std::uint8_t> rest(stream);
      while (!rest.empty()) {
        auto piece = rest.first(std::min(segment, rest.size()));
        rest = rest.subspan(piece.size());
        while (!piece.empty()) {
          piece = piece.subspan(reader.feed(piece));
          vrpn::Decoded m;
          for (auto s = reader.next(m); s != vrpn::ReadStatus::kEnd; s = reader.next(m))
            poses += m.kind == vrpn::MessageKind::kPosQuat && s == vrpn::ReadStatus::kMessage;
        }
      }
    }
    rates.push_back(static_cast<double>(poses) /
                    std::chrono::duration<double>(Clock::now() - start).count());
  }
  print(out, what, (stream.size() - 24 - names.size()) / kPasses, median(rates));
}

void bench_frames(std::ostream& out) {
  mocap::FrameSettings settings;
  settings.up_axis = mocap::UpAxis::kY;
  settings.rotation_rpy_rad = Eigen::Vector3d(0, 0, 0.3);
  const mocap::FrameConverter converter(settings);
  std::vector<double> rates;
  double checksum = 0;
  for (int run = 0; run < kRuns; ++run) {
    const auto start = Clock::now();
    mocap::WorldPose pose;
    for (std::size_t i = 0; i < kPosesPerRun; ++i) {
      const double a = 1e-5 * static_cast<double>(i);
      converter.to_world({a, 1.5, -a}, {0, std::sin(a), 0, std::cos(a)}, pose);
      checksum += pose.yaw;
    }
    rates.push_back(static_cast<double>(kPosesPerRun) /
                    std::chrono::duration<double>(Clock::now() - start).count());
  }
  print(out, "frame conversion (Y-up + fixed yaw)", 0, median(rates));
  if (checksum == 0) out << "(checksum 0)\n";
}

const Registration kRegistration("vrpn", [](std::ostream& out) {
  out << "decoder throughput, median of " << kRuns << " runs of " << kPosesPerRun
      << " poses (the issue needs well over 1000 poses/s)\n";
  bench_datagrams(out, "UDP: 1 Pos_Quat per datagram (capture a)", 1, false);
  bench_datagrams(out, "UDP: 3 sensors per datagram (capture g)", 3, false);
  bench_datagrams(out, "UDP: pos+vel+acc per datagram (capture d)", 1, true);
  bench_datagrams(out, "UDP: 16 Pos_Quat per 1472-byte datagram", 16, false);
  bench_stream(out, "TCP: pos+vel+acc stream, 1448-byte segments", 1448);
  bench_stream(out, "TCP: pos+vel+acc stream, 100-byte segments", 100);
  bench_stream(out, "TCP: pos+vel+acc stream, 64 KiB segments", 65536);
  bench_frames(out);
});

}  // namespace
}  // namespace quadtrack::bench
