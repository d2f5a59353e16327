/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorProfile_h
#define itkColorProfile_h

#include "itkMatrix.h"
#include "itkVector.h"
#include "itkMacro.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <ostream>
#include <string>

namespace itk
{

/** \class ColorProfileEnums
 * \brief Enums for ColorProfile.
 * \ingroup ColorVolume
 */
class ColorProfileEnums
{
public:
  /** \brief The transfer curve between encoded RGB and linear light.
   *
   * - SRGB: IEC 61966-2-1, linear = c/12.92 for c <= 0.04045, else ((c + 0.055)/1.055)^2.4.
   *   Below 0 the linear segment is extended (c/12.92), above 1 the power segment continues.
   * - Gamma: linear = c^gamma for c >= 0. A pure power curve has no linear segment to extend, so
   *   negative values use its odd extension -(-c)^gamma (monotone and invertible).
   * - Linear: linear = c.
   */
  enum class Transfer : uint8_t
  {
    SRGB,
    Gamma,
    Linear
  };
};

inline std::ostream &
operator<<(std::ostream & out, const ColorProfileEnums::Transfer value)
{
  switch (value)
  {
    case ColorProfileEnums::Transfer::SRGB:
      return out << "itk::ColorProfileEnums::Transfer::SRGB";
    case ColorProfileEnums::Transfer::Gamma:
      return out << "itk::ColorProfileEnums::Transfer::Gamma";
    case ColorProfileEnums::Transfer::Linear:
      return out << "itk::ColorProfileEnums::Transfer::Linear";
  }
  return out << "INVALID VALUE FOR itk::ColorProfileEnums::Transfer";
}

/** \class ColorProfile
 * \brief An RGB color space: RGB -> XYZ matrix, reference white and transfer curve.
 *
 * A small value class shared by RGBToLuvImageFilter and LuvToRGBImageFilter. The constants are
 * exactly these (chromaticities are CIE 1931 xy):
 *
 * - SRGB() (the default): IEC 61966-2-1 primaries R (0.64, 0.33), G (0.30, 0.60), B (0.15, 0.06);
 *   white D65 from xy (0.3127, 0.3290); the sRGB transfer curve.
 * - NTSC1953(): the paper's profile (Ebert et al. 2002, section 4.1, "NTSC standard primaries"):
 *   primaries R (0.67, 0.33), G (0.21, 0.71), B (0.14, 0.08); white Illuminant C from
 *   xy (0.3101, 0.3162); gamma 2.2 (or any other gamma given).
 * - NTSC1953Linear(): the same primaries and white, linear input.
 * - FromPrimaries(): any primaries, white and transfer.
 * - FromMatrix(): a user RGB -> XYZ matrix with its white point XYZ and transfer.
 *
 * For the built-in profiles and FromPrimaries() the matrix is derived from the primaries and the
 * white (columns scaled so that RGB (1,1,1) maps to the white with Y = 1), so white maps to
 * u* = v* = 0. The white's u'n, v'n are computed from the white XYZ.
 *
 * \ingroup ColorVolume
 */
class ColorProfile
{
public:
  using MatrixType = Matrix<double, 3, 3>;
  using XYZType = Vector<double, 3>;
  using TransferEnum = ColorProfileEnums::Transfer;

  /** The default profile is sRGB. */
  ColorProfile() { *this = SRGB(); }

  static ColorProfile
  SRGB()
  {
    return FromPrimaries(0.64, 0.33, 0.30, 0.60, 0.15, 0.06, 0.3127, 0.3290, TransferEnum::SRGB, 2.4, "sRGB (D65)");
  }

  static ColorProfile
  NTSC1953(double gamma = 2.2)
  {
    return FromPrimaries(
      0.67, 0.33, 0.21, 0.71, 0.14, 0.08, 0.3101, 0.3162, TransferEnum::Gamma, gamma, "NTSC 1953 (Illuminant C)");
  }

  static ColorProfile
  NTSC1953Linear()
  {
    return FromPrimaries(0.67,
                         0.33,
                         0.21,
                         0.71,
                         0.14,
                         0.08,
                         0.3101,
                         0.3162,
                         TransferEnum::Linear,
                         1.0,
                         "NTSC 1953 (Illuminant C), linear");
  }

  /** Build the profile from primaries' and white's xy chromaticities. Degenerate input (collinear
   * primaries, y = 0) gives a profile whose IsValid() is false; the filters throw at Update(). */
  static ColorProfile
  FromPrimaries(double xr,
                double yr,
                double xg,
                double yg,
                double xb,
                double yb,
                double xw,
                double yw,
                TransferEnum transfer,
                double gamma = 2.2,
                const std::string & name = "custom primaries")
  {
    ColorProfile p(0);
    p.m_Transfer = transfer;
    p.m_Gamma = gamma;
    p.m_Name = name;
    const double xs[3] = { xr, xg, xb };
    const double ys[3] = { yr, yg, yb };
    MatrixType primaries;
    for (unsigned int c = 0; c < 3; ++c)
    {
      primaries(0, c) = xs[c] / ys[c];
      primaries(1, c) = 1.0;
      primaries(2, c) = (1.0 - xs[c] - ys[c]) / ys[c];
    }
    p.m_White[0] = xw / yw;
    p.m_White[1] = 1.0;
    p.m_White[2] = (1.0 - xw - yw) / yw;
    double det = Determinant(primaries);
    if (!(std::isfinite(det) && std::abs(det) > 1e-12) || !std::isfinite(p.m_White[0]) || !std::isfinite(p.m_White[2]))
    {
      p.m_Matrix.Fill(std::numeric_limits<double>::quiet_NaN());
      return p;
    }
    // Scale each primary so that R = G = B = 1 sums to the white: S = P^-1 W.
    const MatrixType inv = Inverse(primaries);
    XYZType s = inv * p.m_White;
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        p.m_Matrix(r, c) = primaries(r, c) * s[c];
      }
    }
    return p;
  }

  /** A user-given linear RGB -> XYZ matrix, its white point XYZ (any scale: L* uses Y/Yn) and
   * transfer curve. */
  static ColorProfile
  FromMatrix(const MatrixType & rgbToXYZ,
             const XYZType & whiteXYZ,
             TransferEnum transfer,
             double gamma = 2.2,
             const std::string & name = "custom matrix")
  {
    ColorProfile p(0);
    p.m_Matrix = rgbToXYZ;
    p.m_White = whiteXYZ;
    p.m_Transfer = transfer;
    p.m_Gamma = gamma;
    p.m_Name = name;
    return p;
  }

  const MatrixType &
  GetRGBToXYZMatrix() const
  {
    return m_Matrix;
  }
  /** Inverse of the RGB -> XYZ matrix (only meaningful when IsValid()). */
  MatrixType
  GetXYZToRGBMatrix() const
  {
    return Inverse(m_Matrix);
  }
  const XYZType &
  GetWhiteXYZ() const
  {
    return m_White;
  }
  TransferEnum
  GetTransfer() const
  {
    return m_Transfer;
  }
  double
  GetGamma() const
  {
    return m_Gamma;
  }
  const std::string &
  GetName() const
  {
    return m_Name;
  }

  /** u'n = 4 Xn / (Xn + 15 Yn + 3 Zn) */
  double
  GetWhiteUPrime() const
  {
    return 4.0 * m_White[0] / (m_White[0] + 15.0 * m_White[1] + 3.0 * m_White[2]);
  }
  /** v'n = 9 Yn / (Xn + 15 Yn + 3 Zn) */
  double
  GetWhiteVPrime() const
  {
    return 9.0 * m_White[1] / (m_White[0] + 15.0 * m_White[1] + 3.0 * m_White[2]);
  }

  /** True when the profile can be used; otherwise \a why says which part is wrong. */
  bool
  IsValid(std::string * why = nullptr) const
  {
    auto fail = [why](const std::string & msg) {
      if (why)
      {
        *why = msg;
      }
      return false;
    };
    for (unsigned int r = 0; r < 3; ++r)
    {
      for (unsigned int c = 0; c < 3; ++c)
      {
        if (!std::isfinite(m_Matrix(r, c)))
        {
          return fail("RGB->XYZ matrix has a non-finite element (degenerate primaries?)");
        }
      }
      if (!std::isfinite(m_White[r]))
      {
        return fail("white point has a non-finite component");
      }
    }
    const double det = Determinant(m_Matrix);
    if (!(std::abs(det) > 1e-12))
    {
      return fail("RGB->XYZ matrix is singular (determinant " + std::to_string(det) + ")");
    }
    const double dw = m_White[0] + 15.0 * m_White[1] + 3.0 * m_White[2];
    if (!(m_White[1] > 0.0) || !(dw > 0.0))
    {
      return fail("white point must have Yn > 0 and Xn + 15 Yn + 3 Zn > 0");
    }
    if (m_Transfer == TransferEnum::Gamma && !(std::isfinite(m_Gamma) && m_Gamma > 0.0))
    {
      return fail("gamma must be finite and > 0, got " + std::to_string(m_Gamma));
    }
    return true;
  }

  /** Encoded value -> linear light (see ColorProfileEnums::Transfer for the curves). Never
   * calls pow() on a negative number. */
  double
  ToLinear(double c) const
  {
    switch (m_Transfer)
    {
      case TransferEnum::SRGB:
        return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4);
      case TransferEnum::Gamma:
        return c >= 0.0 ? std::pow(c, m_Gamma) : -std::pow(-c, m_Gamma);
      case TransferEnum::Linear:
        break;
    }
    return c;
  }

  /** Linear light -> encoded value, the inverse of ToLinear(). */
  double
  FromLinear(double y) const
  {
    switch (m_Transfer)
    {
      case TransferEnum::SRGB:
        return y <= 0.04045 / 12.92 ? y * 12.92 : 1.055 * std::pow(y, 1.0 / 2.4) - 0.055;
      case TransferEnum::Gamma:
        return y >= 0.0 ? std::pow(y, 1.0 / m_Gamma) : -std::pow(-y, 1.0 / m_Gamma);
      case TransferEnum::Linear:
        break;
    }
    return y;
  }

  /** The range of u* (\a uRange) and v* (\a vRange) over the profile's RGB gamut [0,1]^3, rounded
   * outward to whole units. Used as the fixed normalisation window of u* and v* component
   * opacities. Computed from a dense sampling of the cube's surface (where the extremes lie). */
  void
  ComputeLuvGamutRange(double uRange[2], double vRange[2]) const
  {
    double umin = 0, umax = 0, vmin = 0, vmax = 0;
    constexpr int n = 96;
    for (int face = 0; face < 6; ++face)
    {
      const int axis = face / 2;
      const double fixed = (face % 2) ? 1.0 : 0.0;
      for (int i = 0; i <= n; ++i)
      {
        for (int j = 0; j <= n; ++j)
        {
          double rgb[3];
          rgb[axis] = fixed;
          rgb[(axis + 1) % 3] = double(i) / n;
          rgb[(axis + 2) % 3] = double(j) / n;
          double luv[3];
          LinearRGBToLuv(rgb, luv);
          umin = std::min(umin, luv[1]);
          umax = std::max(umax, luv[1]);
          vmin = std::min(vmin, luv[2]);
          vmax = std::max(vmax, luv[2]);
        }
      }
    }
    uRange[0] = std::floor(umin) - 1.0;
    uRange[1] = std::ceil(umax) + 1.0;
    vRange[0] = std::floor(vmin) - 1.0;
    vRange[1] = std::ceil(vmax) + 1.0;
  }

  /** Double-precision reference conversion of one linear RGB triple (no tables, no fast paths). */
  void
  LinearRGBToLuv(const double rgb[3], double luv[3]) const
  {
    constexpr double epsilon = 216.0 / 24389.0;
    constexpr double kappa = 24389.0 / 27.0;
    double xyz[3];
    for (unsigned int r = 0; r < 3; ++r)
    {
      xyz[r] = m_Matrix(r, 0) * rgb[0] + m_Matrix(r, 1) * rgb[1] + m_Matrix(r, 2) * rgb[2];
    }
    const double t = xyz[1] / m_White[1];
    luv[0] = t > epsilon ? 116.0 * std::cbrt(t) - 16.0 : kappa * t;
    const double d = xyz[0] + 15.0 * xyz[1] + 3.0 * xyz[2];
    if (d == 0.0)
    {
      luv[1] = luv[2] = 0.0;
      return;
    }
    luv[1] = 13.0 * luv[0] * (4.0 * xyz[0] / d - GetWhiteUPrime());
    luv[2] = 13.0 * luv[0] * (9.0 * xyz[1] / d - GetWhiteVPrime());
  }

  bool
  operator==(const ColorProfile & o) const
  {
    return m_Matrix == o.m_Matrix && m_White == o.m_White && m_Transfer == o.m_Transfer &&
           (m_Transfer != TransferEnum::Gamma || m_Gamma == o.m_Gamma) && m_Name == o.m_Name;
  }
  bool
  operator!=(const ColorProfile & o) const
  {
    return !(*this == o);
  }

  static double
  Determinant(const MatrixType & m)
  {
    return m(0, 0) * (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) - m(0, 1) * (m(1, 0) * m(2, 2) - m(1, 2) * m(2, 0)) +
           m(0, 2) * (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0));
  }

  /** Adjugate inverse (no exception for singular input: gives non-finite values). */
  static MatrixType
  Inverse(const MatrixType & m)
  {
    const double det = Determinant(m);
    MatrixType inv;
    inv(0, 0) = (m(1, 1) * m(2, 2) - m(1, 2) * m(2, 1)) / det;
    inv(0, 1) = (m(0, 2) * m(2, 1) - m(0, 1) * m(2, 2)) / det;
    inv(0, 2) = (m(0, 1) * m(1, 2) - m(0, 2) * m(1, 1)) / det;
    inv(1, 0) = (m(1, 2) * m(2, 0) - m(1, 0) * m(2, 2)) / det;
    inv(1, 1) = (m(0, 0) * m(2, 2) - m(0, 2) * m(2, 0)) / det;
    inv(1, 2) = (m(0, 2) * m(1, 0) - m(0, 0) * m(1, 2)) / det;
    inv(2, 0) = (m(1, 0) * m(2, 1) - m(1, 1) * m(2, 0)) / det;
    inv(2, 1) = (m(0, 1) * m(2, 0) - m(0, 0) * m(2, 1)) / det;
    inv(2, 2) = (m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0)) / det;
    return inv;
  }

private:
  explicit ColorProfile(int) {}

  MatrixType m_Matrix{};
  XYZType m_White{};
  TransferEnum m_Transfer{ TransferEnum::SRGB };
  double m_Gamma{ 2.4 };
  std::string m_Name;
};

inline std::ostream &
operator<<(std::ostream & os, const ColorProfile & p)
{
  os << p.GetName() << " [transfer " << p.GetTransfer();
  if (p.GetTransfer() == ColorProfileEnums::Transfer::Gamma)
  {
    os << " " << p.GetGamma();
  }
  const ColorProfile::MatrixType & m = p.GetRGBToXYZMatrix();
  os << ", RGB->XYZ ((" << m(0, 0) << ", " << m(0, 1) << ", " << m(0, 2) << "), (" << m(1, 0) << ", " << m(1, 1) << ", "
     << m(1, 2) << "), (" << m(2, 0) << ", " << m(2, 1) << ", " << m(2, 2) << ")), white XYZ (" << p.GetWhiteXYZ()[0]
     << ", " << p.GetWhiteXYZ()[1] << ", " << p.GetWhiteXYZ()[2] << ")]";
  return os;
}

} // end namespace itk

#endif
