// Several bakes at once (see bake_batch.h).
#include "cli/bake_batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <mutex>
#include <string>
#include <thread>

#include "cli/command.h"
#include "cli/output_folder.h"

namespace a2b::cli {
namespace {

// What stderr shows while bakes run; every call may come from any worker.
class Display {
 public:
  Display(size_t bakes, bool quiet) : fraction_(bakes, 0.0), tty_(isatty(fileno(stderr)) && !quiet), quiet_(quiet) {}

  void progress(size_t bake, double fraction, const char* stage) {
    std::lock_guard<std::mutex> lock(mutex_);
    fraction_[bake] = fraction;
    stage_ = stage;
    draw(false);
  }
  void finished(size_t bake, bool failed) {
    std::lock_guard<std::mutex> lock(mutex_);
    fraction_[bake] = 1.0;
    ++done_;
    failed_ += failed;
    draw(true);
  }
  // A line of its own: above the bar on a terminal; `always` prints it even when quiet.
  void say(const std::string& text, bool always) {
    if (quiet_ && !always) return;
    std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", text.c_str());
    drawn_ = false;
    draw(true);
  }
  void end() {
    std::lock_guard<std::mutex> lock(mutex_);
    if (drawn_) std::fprintf(stderr, "\n");
    drawn_ = false;
  }

 private:
  // One bake: the bar and its stage, as a2b bake always showed; several: the
  // bar over all of them and how many are done.
  void draw(bool force) {
    if (!tty_) return;
    double sum = 0;
    for (double f : fraction_) sum += f;
    const int pct = static_cast<int>(std::lround(100 * sum / fraction_.size()));
    if (pct == last_ && !force) return;
    last_ = pct;
    const int width = 30, fill = pct * width / 100;
    std::string what = stage_;
    if (fraction_.size() > 1) {
      what = std::to_string(done_) + "/" + std::to_string(fraction_.size()) + " done";
      if (failed_) what += ", " + std::to_string(failed_) + " failed";
    }
    std::fprintf(stderr, "\r[%s%s] %3d%% %-9s", std::string(fill, '#').c_str(), std::string(width - fill, ' ').c_str(),
                 pct, what.c_str());
    std::fflush(stderr);
    drawn_ = true;
  }

  std::mutex mutex_;
  std::vector<double> fraction_;
  std::string stage_;
  size_t done_ = 0, failed_ = 0;
  int last_ = -1;
  bool drawn_ = false;
  const bool tty_, quiet_;
};

std::string summary(const BakeOptions& o, const BakeResult& r) {
  char line[512];
  std::snprintf(line, sizeof line, "a2b: %s: %.2f s, %lld steps at 96 Hz -> %lld frames at %.3f fps, clip '%s' -> %s",
                o.audio.c_str(), r.audio_seconds, static_cast<long long>(r.steps), static_cast<long long>(r.frames),
                o.fps, r.clip.c_str(), o.output.c_str());
  std::string text = line;
  if (o.keys.reduce) {
    const exporter::KeyReport& k = r.keys;
    std::snprintf(line, sizeof line,
                  "; keys %lld -> %lld, channels %d -> %d, largest deviation %.3f degrees and %.3g m",
                  static_cast<long long>(k.keys_before), static_cast<long long>(k.keys_after), k.channels_before,
                  k.channels_after, k.max_degrees, k.max_distance);
    text += line;
  }
  return text;
}

}  // namespace

int default_parallel_bakes(size_t inputs, int threads_per_bake) {
  const int hardware = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  const int fit = std::max(1, hardware / std::max(1, threads_per_bake));
  return static_cast<int>(std::min<size_t>(inputs, static_cast<size_t>(fit)));
}

int run_bakes(const std::vector<BakeOptions>& bakes, int parallel, bool quiet) {
  Display display(bakes.size(), quiet);
  std::atomic<size_t> next{0};
  std::atomic<int> status{0};
  auto bake_one = [&](size_t i) {
    const BakeOptions& o = bakes[i];
    try {
      OutputFiles outputs({o.output, o.keypoints_out});  // the keypoints are written first: a failure after removes them
      const BakeResult r = bake(o, [&](double f, const char* stage) { display.progress(i, f, stage); });
      outputs.keep();
      display.finished(i, false);
      for (const std::string& w : r.warnings) display.say("a2b: warning: " + w, true);
      display.say(summary(o, r), false);
    } catch (...) {
      Failure failure = current_failure();
      // In a batch a sentence that does not name its input gets it in front.
      if (bakes.size() > 1 && failure.sentence.find(o.audio) == std::string::npos)
        failure.sentence.insert(failure.sentence.find(": ", 4) + 2, o.audio + ": ");
      display.finished(i, true);
      display.say(failure.sentence, true);
      int seen = status.load();
      while (seen < failure.status && !status.compare_exchange_weak(seen, failure.status)) {
      }
    }
  };
  auto worker = [&] {
    for (size_t i = next++; i < bakes.size(); i = next++) bake_one(i);
  };
  std::vector<std::thread> workers;
  for (int w = 1; w < std::min<int>(parallel, static_cast<int>(bakes.size())); ++w) workers.emplace_back(worker);
  worker();
  for (std::thread& t : workers) t.join();
  display.end();
  return status;
}

}  // namespace a2b::cli
