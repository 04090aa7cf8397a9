// The libraries' own error printing, turned off for lbdem's writers.
#include "checked_write.h"

#include <hdf5.h>
#include <vtkObject.h>

namespace lbdem::io {

void silenceLibraryErrors() {
  vtkObject::GlobalWarningDisplayOff();
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
}

}  // namespace lbdem::io
