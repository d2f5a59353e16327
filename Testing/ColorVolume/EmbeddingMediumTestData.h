/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef EmbeddingMediumTestData_h
#define EmbeddingMediumTestData_h

#include "itkImage.h"
#include "itkImageRegionIteratorWithIndex.h"
#include "itkRGBPixel.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace ColorVolumeTest
{
using MediumSlice = itk::Image<itk::RGBPixel<unsigned char>, 2>;

/** A synthetic section: a black frame, a blue medium with lighter streaks and a dark shadow, a
 * textured red and yellow specimen disc (with \a touchFrame moved left so that the frame cuts it;
 * none without \a disc), and (with \a card) a gray card inside the medium; tissue everywhere inside
 * the frame without \a medium. The
 * class of each pixel: 0 frame, 1 medium, 2 streak, 3 shadow, 4 specimen, 5 card. */
inline MediumSlice::Pointer
SyntheticSection(itk::Image<unsigned char, 2>::Pointer & classes,
                 bool card = false,
                 bool medium = true,
                 bool touchFrame = false,
                 bool disc = true)
{
  const itk::Size<2> size{ { 240, 200 } };
  auto image = MediumSlice::New();
  image->SetRegions(size);
  image->Allocate();
  classes = itk::Image<unsigned char, 2>::New();
  classes->SetRegions(size);
  classes->Allocate();
  uint32_t state = 12345u;
  const auto noise = [&state](int amplitude) {
    state = state * 1664525u + 1013904223u;
    return int((state >> 16) % unsigned(2 * amplitude + 1)) - amplitude;
  };
  const auto clamp = [](int v) { return static_cast<unsigned char>(std::min(255, std::max(0, v))); };
  for (itk::ImageRegionIteratorWithIndex<MediumSlice> it(image, image->GetLargestPossibleRegion()); !it.IsAtEnd(); ++it)
  {
    const long x = it.GetIndex()[0], y = it.GetIndex()[1];
    const double dx = (x - (touchFrame ? 70.0 : 130.0)) / 60.0, dy = (y - 95.0) / 50.0;
    const double sx = (x - 48.0) / 40.0, sy = (y - 150.0) / 40.0;
    unsigned char cls;
    int r, g, b;
    if (x < 14 || y < 14 || x >= 226 || y >= 186)
    {
      cls = 0;
      r = 12 + noise(4), g = 12 + noise(4), b = 10 + noise(4);
    }
    else if (!medium || (disc && dx * dx + dy * dy < 1.0))
    {
      cls = 4; // tissue: reds and yellows in small patches
      const unsigned h = unsigned(x / 3 * 73856093u) ^ unsigned(y / 3 * 19349663u);
      const bool fat = (h % 5) == 0;
      r = fat ? 200 + noise(10) : 120 + int(h % 60) + noise(8);
      g = fat ? 170 + noise(10) : 30 + int(h % 25) + noise(6);
      b = fat ? 110 + noise(10) : 25 + int(h % 20) + noise(6);
    }
    else if (card && x >= 170 && x < 210 && y >= 150 && y < 176)
    {
      cls = 5;
      const int v = 60 + 40 * int((x - 170) / 10);
      r = v + noise(2), g = v + noise(2), b = v + noise(2);
    }
    else
    {
      // Blue gel: streaks 15 codes lighter along a diagonal, a shadow that darkens it to 40 %
      // toward its middle, and noise of 8-12 codes per channel.
      const double shadow = std::max(0.0, 1.0 - (sx * sx + sy * sy));
      const bool streak = std::fmod(double(x + 2 * y), 23.0) < 4.0;
      const double k = 1.0 - 0.6 * shadow;
      cls = shadow > 0.3 ? 3 : (streak ? 2 : 1);
      r = int(k * (40 + (streak ? 15 : 0))) + noise(8);
      g = int(k * (80 + (streak ? 15 : 0))) + noise(10);
      b = int(k * (185 + (streak ? 15 : 0))) + noise(12);
    }
    it.Set(itk::RGBPixel<unsigned char>(std::array<unsigned char, 3>{ clamp(r), clamp(g), clamp(b) }.data()));
    classes->SetPixel(it.GetIndex(), cls);
  }
  return image;
}
} // namespace ColorVolumeTest

#endif
