#include "store_fixtures.hpp"

#include "semvtr/core/coco.hpp"

namespace semvtr::test {

Keyframe with_coco_names(Keyframe k) {
  for (Detection& d : k.scene.objects) d.class_name = std::string(coco_class_name(d.class_id));
  return k;
}

}  // namespace semvtr::test
