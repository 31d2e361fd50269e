// The camera model's projection, once, as a template: for doubles in CameraModel and the
// localizer, and for Ceres' Jets in calibration and map optimisation. Parameters are
// laid out in blocks as the optimisers hold them.
#pragma once

namespace zenith {

// The intrinsics block.
enum Intrinsic { kFx, kFy, kCx, kCy, kSkew, kIntrinsicCount };
// The distortion block: k1 k2 p1 p2 k3 k4 k5 k6 (OpenCV order). With k4..k6 zero it is
// plumb_bob; with any of them non-zero, rational_polynomial.
constexpr int kDistortionCount = 8;

// Normalized undistorted (x/z, y/z) -> normalized distorted coordinates. Without
// `rational`, k4..k6 are not read and the radial term has no denominator (plumb_bob,
// cheaper where it is evaluated per dot).
template <typename T>
void DistortNormalized(const T* d, const T& xn, const T& yn, T* xd, T* yd, bool rational = true) {
  const T r2 = xn * xn + yn * yn, r4 = r2 * r2, r6 = r4 * r2;
  T radial = T(1) + d[0] * r2 + d[1] * r4 + d[4] * r6;
  if (rational) radial /= T(1) + d[5] * r2 + d[6] * r4 + d[7] * r6;
  *xd = xn * radial + T(2) * d[2] * xn * yn + d[3] * (r2 + T(2) * xn * xn);
  *yd = yn * radial + d[2] * (r2 + T(2) * yn * yn) + T(2) * d[3] * xn * yn;
}

// A camera-frame point (z > 0) through the distortion and the intrinsics to pixels; fy
// is taken equal to fx when `same_focal` (square pixels).
template <typename T>
void ProjectToPixel(const T* intrinsics, const T* d, const T* p_camera, bool same_focal, T* pixel) {
  T xd, yd;
  DistortNormalized(d, T(p_camera[0] / p_camera[2]), T(p_camera[1] / p_camera[2]), &xd, &yd);
  const T fy = same_focal ? intrinsics[kFx] : intrinsics[kFy];
  pixel[0] = intrinsics[kFx] * xd + intrinsics[kSkew] * yd + intrinsics[kCx];
  pixel[1] = fy * yd + intrinsics[kCy];
}

}  // namespace zenith
