// The distributed render over MPI (world.h). Messages, all to or from rank 0:
//   request (a rank's render thread -> 0): the tile count it computed and the end of the
//     current wave; reply: the next place in the render's tile order, or -1;
//   wave (a rank -> 0, after each wave of a render in waves, a budget's): its tests in the
//     wave; reply (0 -> each rank, once every rank's has come): the wave's tests over all;
//   result (a rank -> 0, once, after its render): its statistics, tile numbers and pixels.
// Rank 0's render threads answer them between tiles and take their own from the same dealer;
// when its tiles run out it answers until every rank has sent its result. MPI is only ever
// called by one thread of a rank at a time (MPI_THREAD_SERIALIZED): under a mutex.

#include <mpi.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <mutex>

#include "penumbra/error.h"
#include "penumbra/stopwatch.h"
#include "world.h"

namespace penumbra::app {
namespace {

enum Tag { kRequest = 1, kTile = 2, kResult = 3, kWave = 4, kWaveTotal = 5 };

// Launched by mpirun: Open MPI's, or a PMI launcher's, size in the environment.
int launched_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_SIZE"})
    if (const char* v = std::getenv(name)) return std::atoi(v);
  return 1;
}

// Places in the render's tile order (tile_order: spread over the image, so that every rank's
// share is too) handed out in turn, up to the current wave's end.
class Dealer {
 public:
  explicit Dealer(std::function<void(size_t, size_t)> progress) : progress_(std::move(progress)) {}
  std::optional<size_t> take(size_t count, size_t end) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (count_ == 0) {
      count_ = count;
      if (progress_) progress_(0, count_);  // the tiles start: ETAs' zero (after any pilot)
    }
    if (count != count_) throw Error("the ranks disagree on the tile count (different scenes?)");
    if (next_ >= std::min(end, count_)) return std::nullopt;
    const size_t place = next_++;
    if (progress_) progress_(next_, count_);
    return place;
  }

 private:
  std::mutex mutex_;
  size_t count_ = 0, next_ = 0;
  std::function<void(size_t, size_t)> progress_;
};

// Rank 0's side of the messages: answers requests from the dealer, keeps results.
class Server {
 public:
  Server(Dealer& dealer, int ranks) : results(size_t(ranks)), dealer_(dealer), ranks_(ranks) {}

  /// Answers what has arrived, without waiting. Returns at once when another thread serves.
  void serve_pending() {
    std::unique_lock<std::mutex> lock(mutex_, std::try_to_lock);
    if (!lock.owns_lock()) return;
    for (;;) {
      MPI_Status status;
      int arrived = 0;
      MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &arrived, &status);
      if (!arrived) return;
      handle(status);
    }
  }
  /// Serves until every other rank has sent its result.
  void serve_until_done() {
    std::lock_guard<std::mutex> lock(mutex_);
    while (done_ < ranks_ - 1) {
      MPI_Status status;
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
      handle(status);
    }
  }

  /// Serves until every other rank has said its tests of the wave; sends each the total with
  /// `own` (rank 0's) and returns it.
  uint64_t gather_wave(uint64_t own) {
    std::lock_guard<std::mutex> lock(mutex_);
    while (wave_reports_ < ranks_ - 1) {
      MPI_Status status;
      MPI_Probe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &status);
      handle(status);
    }
    const uint64_t total = own + wave_tests_;
    wave_tests_ = 0, wave_reports_ = 0;
    for (int rank = 1; rank < ranks_; ++rank)
      MPI_Send(&total, 1, MPI_UINT64_T, rank, kWaveTotal, MPI_COMM_WORLD);
    bytes_sent += uint64_t(ranks_ - 1) * sizeof total, messages_sent += uint64_t(ranks_ - 1);
    return total;
  }

  std::vector<std::vector<char>> results;  // by rank
  uint64_t bytes_sent = 0, messages_sent = 0;

 private:
  void handle(const MPI_Status& status) {
    const int from = status.MPI_SOURCE;
    if (status.MPI_TAG == kRequest) {
      int64_t count_end[2] = {0, 0};
      MPI_Recv(count_end, 2, MPI_INT64_T, from, kRequest, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      const std::optional<size_t> tile = dealer_.take(size_t(count_end[0]), size_t(count_end[1]));
      const int64_t reply = tile ? int64_t(*tile) : -1;
      MPI_Send(&reply, 1, MPI_INT64_T, from, kTile, MPI_COMM_WORLD);
      bytes_sent += sizeof reply, ++messages_sent;
      return;
    }
    if (status.MPI_TAG == kWave) {
      uint64_t tests = 0;
      MPI_Recv(&tests, 1, MPI_UINT64_T, from, kWave, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
      wave_tests_ += tests, ++wave_reports_;
      return;
    }
    int bytes = 0;
    MPI_Get_count(&status, MPI_BYTE, &bytes);
    results[size_t(from)].resize(size_t(bytes));
    MPI_Recv(results[size_t(from)].data(), bytes, MPI_BYTE, from, status.MPI_TAG, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    ++done_;
  }

  std::mutex mutex_;
  Dealer& dealer_;
  int ranks_, done_ = 0;
  int wave_reports_ = 0;  // ranks that have said their tests of the current wave
  uint64_t wave_tests_ = 0;
};

// Rank 0's render threads: serve what has arrived, then take a tile.
class ServingSource final : public TileSource {
 public:
  ServingSource(Dealer& dealer, Server& server) : dealer_(dealer), server_(server) {}
  void start() override {  // every rank built: go
    const Stopwatch clock;
    MPI_Barrier(MPI_COMM_WORLD);
    starting = clock.seconds();
  }
  double starting = 0;
  std::optional<size_t> next(size_t count, size_t end) override {
    server_.serve_pending();
    return dealer_.take(count, end);
  }
  uint64_t end_wave(uint64_t tests) override { return server_.gather_wave(tests); }

 private:
  Dealer& dealer_;
  Server& server_;
};

// A rank's threads ask rank 0, one at a time, and always a few tiles ahead: rank 0 answers
// between its own tiles, so the replies for the next tiles travel while this one renders.
class AskingSource final : public TileSource {
 public:
  void start() override {
    const Stopwatch clock;
    MPI_Barrier(MPI_COMM_WORLD);  // every rank built: go
    starting = clock.seconds();
  }
  std::optional<size_t> next(size_t count, size_t end) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (exhausted_) return std::nullopt;
    const Stopwatch clock;
    while (pending_.size() < kAhead) ask(count, end);
    MPI_Wait(&pending_.front().request, MPI_STATUS_IGNORE);
    const int64_t tile = pending_.front().tile;
    pending_.pop_front();
    if (tile < 0) {  // no more: the replies still on their way say so too
      for (Pending& p : pending_) MPI_Wait(&p.request, MPI_STATUS_IGNORE);
      pending_.clear();
      exhausted_ = true;
    }
    waiting += clock.seconds();
    return tile < 0 ? std::nullopt : std::optional<size_t>(size_t(tile));
  }
  // The wave's tests, to rank 0; the total back. Every reply of the wave has come (the
  // threads stop asking at the first -1 and wait for the rest), so the next wave asks afresh.
  uint64_t end_wave(uint64_t tests) override {
    std::lock_guard<std::mutex> lock(mutex_);
    const Stopwatch clock;
    MPI_Send(&tests, 1, MPI_UINT64_T, 0, kWave, MPI_COMM_WORLD);
    uint64_t total = 0;
    MPI_Recv(&total, 1, MPI_UINT64_T, 0, kWaveTotal, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    bytes_sent += sizeof tests, ++messages_sent;
    exhausted_ = false;
    waiting += clock.seconds();
    return total;
  }
  double waiting = 0, starting = 0;
  uint64_t bytes_sent = 0, messages_sent = 0;

 private:
  static constexpr size_t kAhead = 16;
  struct Pending {
    MPI_Request request = MPI_REQUEST_NULL;
    int64_t tile = -1;
  };
  void ask(size_t count, size_t end) {
    const int64_t message[2] = {int64_t(count), int64_t(end)};
    MPI_Send(message, 2, MPI_INT64_T, 0, kRequest, MPI_COMM_WORLD);
    Pending& p = pending_.emplace_back();  // a deque: its address stays while the reply comes
    MPI_Irecv(&p.tile, 1, MPI_INT64_T, 0, kTile, MPI_COMM_WORLD, &p.request);
    bytes_sent += sizeof message, ++messages_sent;
  }
  std::mutex mutex_;
  bool exhausted_ = false;
  std::deque<Pending> pending_;
};

// A result message: the numbers, then tile numbers, then each tile's pixels channel by channel.
struct ResultHeader {
  uint64_t tiles, visibility_tests, camera_rays, reflection_rays, supersampled_pixels,
      extra_shaded_points, counters, query_widths;
  double busy, waiting, starting, trace, shadow, estimate;
  uint64_t messages_sent;
};

template <class T>
void put(std::vector<char>& out, const T* data, size_t count) {
  const char* p = reinterpret_cast<const char*>(data);
  out.insert(out.end(), p, p + count * sizeof(T));
}

template <class T>
const char* get(const char* in, const char* end, T* data, size_t count) {
  if (size_t(end - in) < count * sizeof(T)) throw Error("a rank's result message is truncated");
  std::memcpy(data, in, count * sizeof(T));
  return in + count * sizeof(T);
}

}  // namespace

World::World() {
  if (launched_size() <= 1) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_SERIALIZED, &provided);
  if (provided < MPI_THREAD_SERIALIZED) {
    MPI_Abort(MPI_COMM_WORLD, 1);
    throw Error("MPI does not allow calls from more than one thread (MPI_THREAD_SERIALIZED)");
  }
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  if (size_ <= 1) {
    MPI_Finalize();
    size_ = 1, rank_ = 0;
  }
}

World::~World() {
  if (size_ > 1) MPI_Finalize();
}

int World::sum(int value) {
  if (size_ <= 1) return value;
  int total = 0;
  MPI_Allreduce(&value, &total, 1, MPI_INT, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

std::vector<std::string> World::gather_all(const std::string& mine) {
  if (size_ <= 1) return {mine};
  const int length = int(mine.size());
  std::vector<int> lengths(static_cast<size_t>(size_)), offsets(static_cast<size_t>(size_));
  MPI_Allgather(&length, 1, MPI_INT, lengths.data(), 1, MPI_INT, MPI_COMM_WORLD);
  int total = 0;
  for (int r = 0; r < size_; ++r) offsets[size_t(r)] = total, total += lengths[size_t(r)];
  std::vector<char> all(size_t(std::max(1, total)));
  MPI_Allgatherv(mine.data(), length, MPI_CHAR, all.data(), lengths.data(), offsets.data(),
                 MPI_CHAR, MPI_COMM_WORLD);
  std::vector<std::string> out;
  for (int r = 0; r < size_; ++r)
    out.emplace_back(all.data() + offsets[size_t(r)], size_t(lengths[size_t(r)]));
  return out;
}

void World::barrier() {
  if (size_ > 1) MPI_Barrier(MPI_COMM_WORLD);
}

int World::abort(int code) {
  if (size_ > 1) MPI_Abort(MPI_COMM_WORLD, code);
  return code;
}

RenderResult World::render(const Scene& scene, RenderParams params, std::vector<RankStats>* ranks) {
  if (!distributed()) return penumbra::render(scene, params);
  const std::vector<std::string> channels = {
      "R", "G", "B", "A", "visibility.tests", "visibility.fraction", "visibility.noise"};
  if (rank_ != 0) {
    AskingSource source;
    params.tile_source = &source;
    params.progress = nullptr;
    RenderResult r = penumbra::render(scene, params);
    const RenderStats& s = r.stats;
    ResultHeader h{s.tiles.size(),          s.visibility_tests,        s.camera_rays,
                   s.reflection_rays,       s.supersampled_pixels,     s.extra_shaded_points,
                   s.counters.size(),       s.query_widths.size(),     s.render_seconds,
                   source.waiting,          source.starting,           s.trace_thread_seconds,
                   s.shadow_thread_seconds, s.estimate_thread_seconds, source.messages_sent + 1};
    std::vector<char> message;
    put(message, &h, 1);
    for (const auto& c : s.counters) put(message, &c.second, 1);
    for (const QueryWidthStats& w : s.query_widths) put(message, &w, 1);
    put(message, s.tiles.data(), s.tiles.size());
    for (size_t tile : s.tiles) {
      const TileRect t = tile_rect(s, tile);
      for (const std::string& c : channels) {
        const std::vector<float>& v = r.image.at(c).values;
        for (int y = t.y0; y < t.y0 + t.height; ++y)
          put(message, v.data() + size_t(y) * size_t(s.width) + size_t(t.x0), size_t(t.width));
      }
    }
    MPI_Send(message.data(), int(message.size()), MPI_BYTE, 0, kResult, MPI_COMM_WORLD);
    return r;
  }

  // Rank 0: its render threads serve the others between tiles (no thread of its own: polling
  // MPI costs a core's time, the very core this rank renders on), then it serves until every
  // rank has sent its result.
  Dealer dealer(params.progress);
  Server server(dealer, size_);
  ServingSource source(dealer, server);
  params.tile_source = &source;
  params.progress = nullptr;
  RenderResult result;
  result = penumbra::render(scene, params);  // on failure, the caller ends the job (abort)
  server.serve_until_done();
  const std::vector<std::vector<char>>& results = server.results;

  RenderStats& s = result.stats;
  RankStats mine{0,
                 s.tiles.size(),
                 s.render_seconds,
                 0,
                 source.starting,
                 server.bytes_sent,
                 server.messages_sent};
  std::vector<RankStats> all{mine};
  for (int rank = 1; rank < size_; ++rank) {
    const std::vector<char>& m = results[size_t(rank)];
    const char *in = m.data(), *end = m.data() + m.size();
    ResultHeader h;
    in = get(in, end, &h, 1);
    if (h.counters != s.counters.size() || h.query_widths > 8)
      throw Error("rank " + std::to_string(rank) + "'s result does not match rank 0's render");
    for (auto& c : s.counters) {
      uint64_t v = 0;
      in = get(in, end, &v, 1);
      c.second += v;
    }
    for (uint64_t w = 0; w < h.query_widths; ++w) {
      QueryWidthStats q;
      in = get(in, end, &q, 1);
      bool found = false;
      for (QueryWidthStats& mine_w : s.query_widths)
        if (mine_w.width == q.width)
          mine_w.queries += q.queries, mine_w.active_lanes += q.active_lanes, found = true;
      if (!found) s.query_widths.push_back(q);
    }
    std::vector<size_t> tiles(h.tiles);
    in = get(in, end, tiles.data(), tiles.size());
    for (size_t tile : tiles) {
      if (tile >= s.tile_count) throw Error("rank " + std::to_string(rank) + " sent a bad tile");
      const TileRect t = tile_rect(s, tile);
      for (const std::string& c : channels) {
        std::vector<float>& v = result.image.find(c)->values;
        for (int y = t.y0; y < t.y0 + t.height; ++y)
          in = get(in, end, v.data() + size_t(y) * size_t(s.width) + size_t(t.x0), size_t(t.width));
      }
    }
    s.visibility_tests += h.visibility_tests, s.camera_rays += h.camera_rays;
    s.reflection_rays += h.reflection_rays, s.supersampled_pixels += h.supersampled_pixels;
    s.extra_shaded_points += h.extra_shaded_points;
    s.trace_thread_seconds += h.trace, s.shadow_thread_seconds += h.shadow;
    s.estimate_thread_seconds += h.estimate;
    all.push_back({rank, tiles.size(), h.busy, h.waiting, h.starting,
                   uint64_t(m.size()) + 8 * (h.messages_sent - 1), h.messages_sent});
  }
  s.tiles.clear();
  if (auto black = black_image_warning(result.image)) s.warnings.push_back(*black);
  if (ranks) *ranks = std::move(all);
  return result;
}

}  // namespace penumbra::app
