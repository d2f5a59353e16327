/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkEmbeddingMediumModel_h
#define itkEmbeddingMediumModel_h

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

namespace itk
{
/** \class EmbeddingMediumModel
 * \brief The colors of a photographic volume's embedding medium (gel, a replaced background): up
 * to a few clusters in CIE L*u*v*, each a mean and a covariance, so that a medium with lighter
 * streaks and dark shadows is described by its own spread rather than by one color and a fixed
 * tolerance. A color is medium when its Mahalanobis distance to some cluster is at most Radius
 * (default 3.5 standard deviations). No cluster: no medium (nothing is medium).
 *
 * Made by EmbeddingMediumCalculator (estimated from the data or from a sample region), or from
 * one color and a tolerance in dE*uv (FromColor: the isotropic cluster whose Radius-sigma sphere
 * is the tolerance's).
 * \ingroup ColorVolume
 */
struct EmbeddingMediumModel
{
  struct Cluster
  {
    double mean[3]{};
    double covariance[3][3]{};
    double inverse[3][3]{}; // of the covariance
    double share{ 0.0 };    // of the medium's samples
  };

  std::vector<Cluster> clusters;
  double radius{ 3.5 };
  /** The camera's dark surround around the medium (the holder's black frame), when there is one:
   * its L*u*v* color. SpecimenMaskImageFilter keeps it out of the specimen. */
  bool framed{ false };
  double frame[3]{};

  bool
  Found() const
  {
    return !clusters.empty();
  }

  /** The squared Mahalanobis distance of \a luv to cluster \a c. */
  static double
  Distance2(const Cluster & c, const double luv[3])
  {
    const double d[3] = { luv[0] - c.mean[0], luv[1] - c.mean[1], luv[2] - c.mean[2] };
    double s = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      for (int j = 0; j < 3; ++j)
      {
        s += d[i] * c.inverse[i][j] * d[j];
      }
    }
    return s;
  }

  /** Whether \a luv is a color of the medium (false for NaN). */
  bool
  Contains(const double luv[3]) const
  {
    const double r2 = radius * radius;
    for (const Cluster & c : clusters)
    {
      if (Distance2(c, luv) <= r2)
      {
        return true;
      }
    }
    return false;
  }

  /** Sets the inverse of \a c's covariance (false when it is singular). */
  static bool
  Invert(Cluster & c)
  {
    const auto & m = c.covariance;
    const double det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1]) -
                       m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0]) +
                       m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
    if (!(std::isfinite(det) && det > 0.0))
    {
      return false;
    }
    const double inv = 1.0 / det;
    c.inverse[0][0] = (m[1][1] * m[2][2] - m[1][2] * m[2][1]) * inv;
    c.inverse[0][1] = (m[0][2] * m[2][1] - m[0][1] * m[2][2]) * inv;
    c.inverse[0][2] = (m[0][1] * m[1][2] - m[0][2] * m[1][1]) * inv;
    c.inverse[1][0] = (m[1][2] * m[2][0] - m[1][0] * m[2][2]) * inv;
    c.inverse[1][1] = (m[0][0] * m[2][2] - m[0][2] * m[2][0]) * inv;
    c.inverse[1][2] = (m[0][2] * m[1][0] - m[0][0] * m[1][2]) * inv;
    c.inverse[2][0] = (m[1][0] * m[2][1] - m[1][1] * m[2][0]) * inv;
    c.inverse[2][1] = (m[0][1] * m[2][0] - m[0][0] * m[2][1]) * inv;
    c.inverse[2][2] = (m[0][0] * m[1][1] - m[0][1] * m[1][0]) * inv;
    return true;
  }

  /** One color \a luv with a tolerance of \a tolerance dE*uv: one isotropic cluster of standard
   * deviation tolerance / radius. */
  static EmbeddingMediumModel
  FromColor(const double luv[3], double tolerance, double radius = 3.5)
  {
    EmbeddingMediumModel model;
    model.radius = radius;
    Cluster c;
    const double sigma = tolerance / radius;
    for (int i = 0; i < 3; ++i)
    {
      c.mean[i] = luv[i];
      c.covariance[i][i] = sigma * sigma;
    }
    c.share = 1.0;
    if (Invert(c))
    {
      model.clusters.push_back(c);
    }
    return model;
  }

  /** One line: the clusters' means, spreads and shares, and the radius, e.g. "2 clusters: L*u*v*
   * (33.5, -18.2, -30.8) +- (5.7, 3.9, 4.7) 81%, ..., within 2.6 standard deviations". */
  std::string
  Describe() const
  {
    if (clusters.empty())
    {
      return "no medium";
    }
    std::ostringstream os;
    os.setf(std::ios::fixed);
    os.precision(1);
    os << clusters.size() << (clusters.size() == 1 ? " cluster: " : " clusters: ");
    for (size_t k = 0; k < clusters.size(); ++k)
    {
      const Cluster & c = clusters[k];
      os << (k ? ", " : "") << "L*u*v* (" << c.mean[0] << ", " << c.mean[1] << ", " << c.mean[2] << ") +- ("
         << std::sqrt(c.covariance[0][0]) << ", " << std::sqrt(c.covariance[1][1]) << ", "
         << std::sqrt(c.covariance[2][2]) << ") " << int(std::lround(100.0 * c.share)) << "%";
    }
    os << ", within " << radius << " standard deviations";
    return os.str();
  }
};
} // end namespace itk

#endif
