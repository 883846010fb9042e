// Large float buffers backed by transparent huge pages, for the stages whose
// buffers are tens or hundreds of MB (the decoded samples, the features).
#pragma once

#include <cstddef>
#include <vector>

namespace a2b {

// Reserves room for `count` floats in `buffer` and asks the kernel to back it
// with transparent huge pages: filling hundreds of MB 4 KB page by page costs
// a page fault each (on a virtual machine a host fault too), more than the
// MFCC's log. Only advice: where THP is off it changes nothing.
void reserve_in_huge_pages(std::vector<float>& buffer, std::size_t count);

}  // namespace a2b
