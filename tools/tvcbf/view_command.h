#pragma once
// `tvcbf view DIR [--out FILE] [--max-frames N]`: writes DIR/replay.html, a
// self-contained page (three.js and the viewer inlined, no external URL) that
// replays the run in DIR in 3D with the h curves under it. It reads what
// `tvcbf run` wrote: DIR/log.csv, DIR/geometry.json and (if present)
// DIR/summary.json. `tvcbf run ... --viewer` calls the same writer. The page
// and its data: docs/cli.md ("Replay viewer"); the page's source: viewer/.

#include <cstddef>
#include <stdexcept>
#include <string>

#include "tvcbf/command.h"
#include "tvcbf/common/check.h"

namespace tvcbf::tool {

/// Default and largest useful number of frames in a page.
inline constexpr int kReplayMaxFrames = 2000;

/// An unusable run directory (missing or malformed inputs): exit code kExitUsage.
class ReplayInputError : public InputError {
 public:
  using InputError::InputError;
};

struct ReplayStats {
  std::string file;    ///< the page written
  int ticks = 0;       ///< rows of log.csv
  int frames = 0;      ///< frames in the page (<= max_frames)
  std::size_t bytes = 0;
};

/// Writes the replay page of the run in `dir` to `out_file` (empty: dir/replay.html),
/// the log downsampled uniformly to at most `max_frames` (>= 2) frames, first and
/// last tick kept. Throws ReplayInputError for unusable inputs and
/// std::runtime_error when the page cannot be written.
ReplayStats WriteReplayPage(const std::string& dir, const std::string& out_file = "",
                            int max_frames = kReplayMaxFrames);

/// Whether this binary has the viewer built in (cmake -DTVCBF_VIEWER=ON, the default).
bool ReplayViewerAvailable();
/// The bundled three.js version ("" without the viewer).
std::string ReplayThreeVersion();

struct ViewOptions {
  std::string dir;
  std::string out_file;
  int max_frames = kReplayMaxFrames;
  bool quiet = false;
};

Command AddViewCommand(CLI::App& app);

/// Runs the command; returns the exit code.
int RunViewCommand(const ViewOptions& options);

}  // namespace tvcbf::tool
