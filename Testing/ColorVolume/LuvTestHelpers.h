/*=========================================================================
 *
 *  ColorVol tests: what the color conversion tests share: pixel types, an independent
 *  long-double reference of the CIE formulas, and a profile that takes the general path.
 *
 *=========================================================================*/
#ifndef LuvTestHelpers_h
#define LuvTestHelpers_h

#include "itkColorProfile.h"
#include "itkRGBPixel.h"
#include "itkRGBToLuvImageFilter.h"
#include "itkVector.h"

#include <cmath>

namespace LuvTest
{
using RGB8 = itk::RGBPixel<unsigned char>;
using RGB16 = itk::RGBPixel<unsigned short>;
using RGBF = itk::RGBPixel<float>;
using RGBD = itk::RGBPixel<double>;
using LuvF = itk::Vector<float, 3>;
using LuvD = itk::Vector<double, 3>;

/** An independent long-double reference of the CIE formulas: its own matrix derivation from
 * the primaries (Cramer's rule), its own transfer curves, libm cbrtl. */
struct Reference
{
  long double M[3][3];
  long double white[3];
  int transfer; // 0 sRGB, 1 gamma, 2 linear
  long double gamma;

  Reference(long double xr,
            long double yr,
            long double xg,
            long double yg,
            long double xb,
            long double yb,
            long double xw,
            long double yw,
            int tr,
            long double g)
    : transfer(tr), gamma(g)
  {
    const long double x[3] = { xr, xg, xb }, y[3] = { yr, yg, yb };
    long double P[3][3];
    for (int c = 0; c < 3; ++c)
    {
      P[0][c] = x[c] / y[c];
      P[1][c] = 1.0L;
      P[2][c] = (1.0L - x[c] - y[c]) / y[c];
    }
    white[0] = xw / yw;
    white[1] = 1.0L;
    white[2] = (1.0L - xw - yw) / yw;
    auto det3 = [](long double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const long double D = det3(P);
    long double S[3];
    for (int c = 0; c < 3; ++c)
    {
      long double Q[3][3];
      for (int r = 0; r < 3; ++r)
      {
        for (int k = 0; k < 3; ++k)
        {
          Q[r][k] = (k == c) ? white[r] : P[r][k];
        }
      }
      S[c] = det3(Q) / D;
    }
    for (int r = 0; r < 3; ++r)
    {
      for (int c = 0; c < 3; ++c)
      {
        M[r][c] = P[r][c] * S[c];
      }
    }
  }

  static Reference
  SRGB()
  {
    return Reference(0.64L, 0.33L, 0.30L, 0.60L, 0.15L, 0.06L, 0.3127L, 0.3290L, 0, 2.4L);
  }
  static Reference
  NTSC(int tr, long double g)
  {
    return Reference(0.67L, 0.33L, 0.21L, 0.71L, 0.14L, 0.08L, 0.3101L, 0.3162L, tr, g);
  }

  long double
  Linear(long double c) const
  {
    switch (transfer)
    {
      case 0:
        return c <= 0.04045L ? c / 12.92L : powl((c + 0.055L) / 1.055L, 2.4L);
      case 1:
        return c >= 0 ? powl(c, gamma) : -powl(-c, gamma);
      default:
        return c;
    }
  }

  void
  LuvFromLinear(const long double rgb[3], long double luv[3]) const
  {
    long double X = 0, Y = 0, Z = 0;
    for (int c = 0; c < 3; ++c)
    {
      X += M[0][c] * rgb[c];
      Y += M[1][c] * rgb[c];
      Z += M[2][c] * rgb[c];
    }
    const long double eps = 216.0L / 24389.0L, kappa = 24389.0L / 27.0L;
    const long double t = Y / white[1];
    const long double L = t > eps ? 116.0L * cbrtl(t) - 16.0L : kappa * t;
    const long double d = X + 15 * Y + 3 * Z;
    const long double dn = white[0] + 15 * white[1] + 3 * white[2];
    luv[0] = L;
    if (d == 0)
    {
      luv[1] = luv[2] = 0;
      return;
    }
    luv[1] = 13 * L * (4 * X / d - 4 * white[0] / dn);
    luv[2] = 13 * L * (9 * Y / d - 9 * white[1] / dn);
  }

  void
  Luv(long double r, long double g, long double b, long double luv[3]) const
  {
    const long double rgb[3] = { Linear(r), Linear(g), Linear(b) };
    LuvFromLinear(rgb, luv);
  }
};

template <typename TIn, typename TOut = LuvF>
inline TOut
Convert(const TIn & in, const itk::ColorProfile & profile = itk::ColorProfile::SRGB())
{
  using InImage = itk::Image<TIn, 2>;
  using OutImage = itk::Image<TOut, 2>;
  auto image = InImage::New();
  image->SetRegions(typename InImage::SizeType{ { 1, 1 } });
  image->Allocate();
  image->FillBuffer(in);
  auto filter = itk::RGBToLuvImageFilter<InImage, OutImage>::New();
  filter->SetInput(image);
  filter->SetProfile(profile);
  filter->Update();
  return filter->GetOutput()->GetPixel({ { 0, 0 } });
}

template <typename T>
inline bool
AllFinite(const T & v)
{
  return std::isfinite(double(v[0])) && std::isfinite(double(v[1])) && std::isfinite(double(v[2]));
}

inline double
DeltaE(const LuvF & a, const long double ref[3])
{
  const long double d0 = a[0] - ref[0], d1 = a[1] - ref[1], d2 = a[2] - ref[2];
  return double(sqrtl(d0 * d0 + d1 * d1 + d2 * d2));
}

/** A user matrix whose Z row has a large negative blue coefficient: d = X + 15Y + 3Z changes sign
 * among the 8-bit colors, so u' - u'n and v' - v'n saturate near d = 0. */
inline itk::ColorProfile
UnboundedProfile()
{
  itk::ColorProfile::MatrixType m;
  const double rows[3][3] = { { 0.4124, 0.3576, 0.1805 }, { 0.2126, 0.7152, 0.0722 }, { 0.0193, 0.1192, -2.0 } };
  itk::ColorProfile::XYZType white;
  for (unsigned int r = 0; r < 3; ++r)
  {
    white[r] = 0;
    for (unsigned int c = 0; c < 3; ++c)
    {
      m(r, c) = rows[r][c];
      white[r] += rows[r][c];
    }
  }
  white[2] = 1.089; // the white's Z positive, as D65's
  return itk::ColorProfile::FromMatrix(m, white, itk::ColorProfile::TransferEnum::SRGB, 2.4, "unbounded test matrix");
}
} // namespace LuvTest

#endif
