<?xml version="1.0" encoding="UTF-8"?>
<component type="desktop-application">
  <id>org.tetdrill.TetDrill</id>
  <metadata_license>CC0-1.0</metadata_license>
  <project_license>AGPL-3.0-or-later</project_license>
  <name>TetDrill</name>
  <summary>Rehearse surgical bone drilling on tetrahedral meshes from CT</summary>
  <description>
    <p>
      TetDrill loads a CT volume (DICOM, NIfTI, NRRD, MetaImage), segments the bone by a Hounsfield
      threshold, builds a tetrahedral mesh with TetGen and lets surgeons and educators drill it with
      a mouse or a haptic device. Drilling is represented below the resolution of the mesh by a
      hierarchical subdivision of every tetrahedron (Turini, Ganovelli, Montani 2006).
    </p>
    <p>
      Drilled bones can be exported as VTU, VTP and STL for teaching and 3D printing, and every step
      can be scripted from the tetdrill command line.
    </p>
  </description>
  <launchable type="desktop-id">org.tetdrill.TetDrill.desktop</launchable>
  <developer_name>TetDrill developers</developer_name>
  <url type="homepage">https://tetdrill.invalid</url>
  <categories>
    <category>Education</category>
    <category>Science</category>
    <category>MedicalSoftware</category>
  </categories>
  <content_rating type="oars-1.1"/>
  <releases>
    <release version="0.1.0" date="2026-12-13">
      <description><p>First release: erosion core, CT meshing, haptics, desktop application.</p></description>
    </release>
  </releases>
</component>
