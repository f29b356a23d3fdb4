<!-- SPDX-FileCopyrightText: Copyright (c) 2026 the OctreeRayCast developers -->
<!-- SPDX-License-Identifier: BSD-3-Clause -->
<!-- The representation "Octree Ray Cast Volume": ParaView's volume representation of image data
     (UniformGridVolumeRepresentation, whose properties it inherits and shares, so that the Color Map
     Editor, the unit distance, shading and the transforms drive it), rendered by the octree ray
     caster; plus the caster's own settings. -->
<ServerManagerConfiguration>
  <ProxyGroup name="representations">
    <RepresentationProxy name="OctreeRayCastVolumeRepresentation"
      class="vtkOctreeRayCastVolumeRepresentation"
      processes="client|renderserver|dataserver"
      base_proxygroup="representations"
      base_proxyname="UniformGridVolumeRepresentation">
      <Documentation>
        ParaView's volume representation of image data, rendered by octree-classified parallel ray
        casting (Yu, Li and Liu): on every rank of the session, each with its piece of the data.
      </Documentation>
      <IntVectorProperty name="OctreeLeafSize" label="Octree Leaf Size" command="SetLeafSize"
        number_of_elements="1" default_values="8">
        <IntRangeDomain name="range" min="0" max="64"/>
        <Documentation>Cells along each edge of an octree leaf; 0 marches every ray whole.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OctreeSampleDistance" label="Octree Sample Distance"
        command="SetSampleDistance" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0"/>
        <Documentation>World distance between samples; 0 for half the smallest spacing.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OctreeEarlyRayTermination" label="Early Ray Termination"
        command="SetEarlyRayTermination" number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Stop a ray once it is (nearly) opaque.</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OctreePreIntegration" label="Preintegration"
        command="SetPreIntegration" number_of_elements="1" default_values="0">
        <BooleanDomain name="bool"/>
        <Documentation>Integrate each step's interval whole from the scalars at its ends.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OctreeMaximumError" label="Maximum Error"
        command="SetMaximumError" number_of_elements="1" default_values="0">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Render to an error bound instead of at one step: about the largest error per
          channel (0-1 scale), each octree leaf at its own step; 0: off.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OctreeSchedule" label="Task Schedule" command="SetSchedule"
        number_of_elements="1" default_values="2">
        <EnumerationDomain name="enum">
          <Entry value="0" text="Contiguous"/>
          <Entry value="1" text="Interleaved"/>
          <Entry value="2" text="Stealing"/>
          <Entry value="3" text="Interleaved + stealing"/>
        </EnumerationDomain>
        <Documentation>How image tasks go to the ranks (the paper's section 2.3).</Documentation>
      </IntVectorProperty>
      <IntVectorProperty name="OctreeBrickSize" label="Brick Size" command="SetBrickSize"
        number_of_elements="1" default_values="32">
        <IntRangeDomain name="range" min="1"/>
        <Documentation>Cells along each edge of a brick of the distributed shared buffer.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OctreeCacheFraction" label="Brick Cache Fraction"
        command="SetCacheFraction" number_of_elements="1" default_values="0.2">
        <DoubleRangeDomain name="range" min="0" max="1"/>
        <Documentation>Each rank's cache of remote bricks, as a fraction of the volume.</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OctreeHostSharing" label="Host Sharing" command="SetHostSharing"
        number_of_elements="1" default_values="1">
        <BooleanDomain name="bool"/>
        <Documentation>Ranks on one host share their bricks in one MPI shared-memory window.</Documentation>
      </IntVectorProperty>
      <DoubleVectorProperty name="OctreeRenderedSamples" command="GetRenderedSamples"
        information_only="1" number_of_elements="1" default_values="0">
        <Documentation>Trilinear samples the last frame took (over all ranks).</Documentation>
      </DoubleVectorProperty>
      <IntVectorProperty name="OctreeRenderedRanks" command="GetRenderedRanks"
        information_only="1" number_of_elements="1" default_values="0">
        <Documentation>Ranks that rendered the last frame.</Documentation>
      </IntVectorProperty>
    </RepresentationProxy>

    <Extension name="UniformGridRepresentation">
      <RepresentationType subproxy="OctreeRayCastVolumeRepresentation" text="Octree Ray Cast Volume"/>
      <SubProxy>
        <Proxy name="OctreeRayCastVolumeRepresentation" proxygroup="representations"
          proxyname="OctreeRayCastVolumeRepresentation"/>
        <ShareProperties subproxy="VolumeRepresentation">
          <Exception name="Input"/>
          <Exception name="Visibility"/>
        </ShareProperties>
        <ExposedProperties>
          <PropertyGroup label="Octree Ray Cast">
            <Property name="OctreeLeafSize"/>
            <Property name="OctreeSampleDistance"/>
            <Property name="OctreeEarlyRayTermination"/>
            <Property name="OctreePreIntegration"/>
            <Property name="OctreeMaximumError"/>
            <Property name="OctreeSchedule"/>
            <Property name="OctreeBrickSize"/>
            <Property name="OctreeCacheFraction"/>
            <Property name="OctreeHostSharing"/>
            <Property name="OctreeRenderedSamples" panel_visibility="never"/>
            <Property name="OctreeRenderedRanks" panel_visibility="never"/>
            <Hints>
              <PropertyWidgetDecorator type="GenericDecorator" mode="visibility"
                property="Representation" value="Octree Ray Cast Volume"/>
            </Hints>
          </PropertyGroup>
        </ExposedProperties>
      </SubProxy>
    </Extension>
  </ProxyGroup>
</ServerManagerConfiguration>
