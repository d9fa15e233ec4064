// Owns one lib3mf 1.8 object handle (released on destruction), for the 3MF writer and the
// readers of 3MF files. Include only where lib3mf is linked.
#pragma once

#include <Model/COM/NMR_DLLInterfaces.h>

namespace cs {

class Lib3mfHandle {
 public:
  Lib3mfHandle() = default;
  Lib3mfHandle(const Lib3mfHandle&) = delete;
  Lib3mfHandle& operator=(const Lib3mfHandle&) = delete;
  ~Lib3mfHandle() {
    if (ptr_ != nullptr) NMR::lib3mf_release(ptr_);
  }
  NMR::PLib3MFBase* get() const { return ptr_; }
  NMR::PLib3MFBase** out() { return &ptr_; }

 private:
  NMR::PLib3MFBase* ptr_ = nullptr;
};

}  // namespace cs
