<library path="lib/libterp_costmap_layer_plugin">
  <class type="terp_costmap_layer::TerpCostmapLayer" base_class_type="costmap_2d::Layer">
    <description>
      TERP's attention-weighted terrain cost-map (point cloud -> OctoMap -> elevation map -> E_N ->
      attention mask -> cost-map, C_max -> lethal) as a costmap_2d layer.
    </description>
  </class>
</library>
