// Detection stage 1: the brightness level that separates dots from the background.
//
// A global level comes from the median and noise of a sparse subsample. One SIMD pass
// marks the 16 x 16 tiles with a pixel at or above the global level "active", and only
// they are searched further. An active tile's background is the
// median of the 3 x 3 tile medians around it (robust to a dot or lamp covering a few
// tiles, unbiased on the slope of a sunlight patch), and its level that background plus
// the contrast, never below the global level. Lamps and sunlight thus raise the level
// where they are, and nowhere else, and dark tiles cost one SIMD pass.
#pragma once

#include <cmath>
#include <cstdint>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace zenith::detect {

struct ThresholdOptions {
  enum class Mode {
    kFixed,      // use fixed_level_dn
    kAutomatic,  // from the image statistics, every frame
  };
  Mode mode = Mode::kAutomatic;
  // Level in image DN (8-bit: 0..255; 16-bit images: their own range) for kFixed.
  double fixed_level_dn = 100.0;
  // kAutomatic: level = local background + max(min_contrast_fraction * full scale,
  // noise_k * noise). Raising min_contrast_fraction rejects more faint clutter but loses
  // dim dots at the edge of the illuminator's beam (at 0.08, a wide lens's corners: 16 %
  // of the landmarks of rational_110 and 1.2 % of illuminator_falloff more are missed).
  double min_contrast_fraction = 0.06;
  double noise_k = 8.0;
  // Shot noise: the noise term of a tile's level grows with the square root of its
  // background over the frame's (a glow at half full scale is noisier than the dark
  // ceiling the noise was measured on). The contrast floor covers that at the default
  // floor; a lower floor needs this.
  bool noise_grows_with_background = false;
  // A tile's level also covers how far the background climbs from the tile's centre to
  // its edge on a slope (the flank of a glow or of a sunlight patch), which the contrast
  // alone leaves cut into blobs along the slope's bright side when it is low. The second
  // look's levels use it; at the full-resolution contrast it costs more dots on the flanks
  // than it saves.
  bool level_covers_background_slope = false;
  // A tile on a slope of the background (a glow's flank) has a level and a background
  // that follow the slope across it, planes through the tile's centre: a constant level
  // there leaves the slope's bright side over it (one blob with any dot beside it) and
  // the dots on its dark side under it. The slope is the least-squares plane through the
  // medians of the tile and its 8 neighbours; it counts where the medians are off it by at
  // most slope_max_rms_fraction of the contrast (RMS; a lamp or a sunlight patch's edge is
  // no plane), where at most slope_max_samples_off of the tile's own median samples are
  // off it by more than half the contrast (a dot or a speck covers one or two; texture,
  // or an edge inside the tile between flat neighbours, such as the black frame of a
  // painting, many), and where it climbs at least slope_min_climb_fraction of the
  // contrast from the tile's centre to its edge (below that a plane changes nothing). The
  // second looks cover their slopes instead (level_covers_background_slope).
  bool level_follows_background_slope = true;
  double slope_min_climb_fraction = 0.25;
  double slope_max_rms_fraction = 0.5;
  int slope_max_samples_off = 3;
  // Tile side in pixels (a multiple of 16). Dots up to about 2 tiles across are fine.
  int tile_px = 16;
  // Every sample_stride-th pixel of every sample_stride-th row of a tile feeds its
  // median; the global statistics use twice the stride.
  int sample_stride = 4;

  bool IsValid(std::string* why) const;
};

struct ThresholdResult {
  // The global level (the fixed level in kFixed); no tile's level is below it.
  double level_dn = 0.0;
  double background_dn = 0.0;  // median of the global subsample
  double noise_dn = 0.0;       // robust standard deviation of the background
  double full_scale_dn = 255.0;
  int tile_px = 16;
  int tiles_x = 0, tiles_y = 0;
  std::vector<int> tile_level_dn;         // row-major; pixels >= their tile's level are bright
  std::vector<float> tile_background_dn;  // row-major
  std::vector<std::uint8_t> tile_active;  // row-major; 0: no pixel reaches the global level

  // Per tile, the slope of its level and background plane in DN per pixel along u and v
  // (0 on flat tiles); empty when no tile is sloped.
  std::vector<float> tile_slope_u_dn, tile_slope_v_dn;
  int TileLevel(int u, int v) const { return tile_level_dn[(v / tile_px) * tiles_x + u / tile_px]; }
  bool Sloped(int tile_index) const {
    return !tile_slope_u_dn.empty() &&
           (tile_slope_u_dn[tile_index] != 0.0f || tile_slope_v_dn[tile_index] != 0.0f);
  }
  // A sloped tile's level and background along one image row: their values at the
  // tile's centre column, and the slope along u.
  struct SlopedRow {
    double level_dn, background_dn;
    double slope_u_dn;
    double centre_u;
  };
  SlopedRow SlopedRowOf(int tile_index, int v) const {
    const double half = 0.5 * (tile_px - 1);
    const double dv = v - ((tile_index / tiles_x) * tile_px + half);
    return {tile_level_dn[tile_index] + tile_slope_v_dn[tile_index] * dv,
            tile_background_dn[tile_index] + tile_slope_v_dn[tile_index] * dv,
            tile_slope_u_dn[tile_index], (tile_index % tiles_x) * tile_px + half};
  }
  // Never below level_dn, never above full scale.
  double LevelOnRow(const SlopedRow& row, int u) const {
    const double level = row.level_dn + row.slope_u_dn * (u - row.centre_u);
    return level < level_dn ? level_dn : level > full_scale_dn ? full_scale_dn : level;
  }
  int BackgroundOnRow(const SlopedRow& row, int u) const {
    return static_cast<int>(std::lround(row.background_dn + row.slope_u_dn * (u - row.centre_u)));
  }
  // Pixels at or above it are bright: the tile's level, on a sloped tile its plane.
  double LevelAt(int u, int v) const {
    const int i = (v / tile_px) * tiles_x + u / tile_px;
    return Sloped(i) ? LevelOnRow(SlopedRowOf(i, v), u) : tile_level_dn[i];
  }
  // The background under pixel (u, v), a whole number: the tile's, on a sloped tile its
  // plane rounded.
  int BackgroundAt(int u, int v) const {
    const int i = (v / tile_px) * tiles_x + u / tile_px;
    return Sloped(i) ? BackgroundOnRow(SlopedRowOf(i, v), u)
                     : static_cast<int>(tile_background_dn[i]);
  }
  float TileBackground(int u, int v) const {
    return tile_background_dn[(v / tile_px) * tiles_x + u / tile_px];
  }
};

// image: CV_8UC1 or CV_16UC1 (16-bit full scale taken as the image's maximum-bit range,
// i.e. 4095 when no sample exceeds it, else 65535). known_noise_dn > 0: the image's noise
// as known, not measured (a smoothed image: its neighbouring pixels share their noise, so
// their differences understate it).
ThresholdResult ComputeThreshold(const cv::Mat& image, const ThresholdOptions& options,
                                 double known_noise_dn = 0.0);

}  // namespace zenith::detect
