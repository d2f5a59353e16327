/*=========================================================================
 *
 *  ColorVol: ITK filters for volume rendering photographic color volumes.
 *  Licensed under the Apache License, Version 2.0.
 *
 *=========================================================================*/
#ifndef itkColorVolumeOutputBufferRecycler_h
#define itkColorVolumeOutputBufferRecycler_h

#include "itkColorVolumeAllocators.h"

namespace itk
{
namespace ColorVolumeDetail
{
/** Recycles a filter's output buffer across updates. ITK's pipeline drops the output's pixel
 * container before every update (Image::Initialize, called from PrepareOutputs), so a re-executed
 * filter (a parameter changed, or the next piece of a streamed pipeline) would write into freshly
 * mapped memory, whose page faults and zeroing cost a fast filter a large part of its time. A
 * filter that owns an OutputBufferRecycler calls Allocate() from its
 * AllocateOutputs(); it hands the previous container back to the output when
 * - nobody else holds it (its reference count is the recycler's alone: not after the user kept
 *   the old image through DisconnectPipeline() or kept its container),
 * - it manages its own memory and holds at least the new region's pixels, but not more than twice
 *   as many (a small piece after a whole volume gets its own, smaller buffer), and
 * - neither the output's ReleaseDataFlag nor the global one is on (then the memory must go).
 * Otherwise it allocates as ImageSource does, into an AlignedImportImageContainer. The pixel values
 * are not initialised either way, as in ImageSource::AllocateOutputs. */
template <typename TImage>
class OutputBufferRecycler
{
public:
  void
  Allocate(TImage * output)
  {
    output->SetBufferedRegion(output->GetRequestedRegion());
    const bool release = output->GetReleaseDataFlag() || TImage::GetGlobalReleaseDataFlag();
    const auto pixels = output->GetBufferedRegion().GetNumberOfPixels();
    auto * old = m_Container.GetPointer();
    if (!release && old != nullptr && old != output->GetPixelContainer() && old->GetReferenceCount() == 1 &&
        old->GetContainerManageMemory() && old->Capacity() >= pixels && old->Capacity() / 2 <= pixels)
    {
      output->SetPixelContainer(old);
    }
    m_Container = nullptr; // a buffer not reused is freed before the new one is allocated
    if (output->GetPixelContainer() == nullptr || output->GetPixelContainer()->Capacity() < pixels)
    {
      // A fresh container (PrepareOutputs leaves the output an empty one): aligned allocation.
      output->SetPixelContainer(AlignedImportImageContainer<typename TImage::PixelContainer::ElementIdentifier,
                                                            typename TImage::PixelType>::New());
    }
    output->Allocate();
    if (!release)
    {
      m_Container = output->GetPixelContainer();
    }
  }

  /** The container kept for the next update (null when none). */
  const typename TImage::PixelContainer *
  GetKeptContainer() const
  {
    return m_Container.GetPointer();
  }

private:
  typename TImage::PixelContainerPointer m_Container;
};
} // end namespace ColorVolumeDetail
} // end namespace itk

#endif
