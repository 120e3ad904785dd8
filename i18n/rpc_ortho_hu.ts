<?xml version="1.0" encoding="utf-8"?>
<!DOCTYPE TS>
<TS version="2.1" language="hu_HU">
<context>
    <name>FiducialsDock</name>
    <message>
        <source> mm</source>
        <translation> mm</translation>
    </message>
    <message>
        <source> px</source>
        <translation> px</translation>
    </message>
    <message>
        <source> µm</source>
        <translation> µm</translation>
    </message>
    <message>
        <source>(choose a raster layer or open a file)</source>
        <translation>(válasszon raszterréteget vagy nyisson meg egy fájlt)</translation>
    </message>
    <message>
        <source>Add a mark to the table first (its calibrated ξ, η in mm).</source>
        <translation>Először vegyen fel egy keretjelet a táblázatba (kalibrált ξ, η mm-ben).</translation>
    </message>
    <message>
        <source>Add distortion row</source>
        <translation>Elrajzolási sor hozzáadása</translation>
    </message>
    <message>
        <source>Add mark</source>
        <translation>Új keretjel</translation>
    </message>
    <message>
        <source>Add row</source>
        <translation>Sor hozzáadása</translation>
    </message>
    <message>
        <source>Affine (6 parameters)</source>
        <translation>Affin (6 paraméter)</translation>
    </message>
    <message>
        <source>Angles</source>
        <translation>Szögek</translation>
    </message>
    <message>
        <source>Angles (°)</source>
        <translation>Szögek (°)</translation>
    </message>
    <message>
        <source>Autosave off: move or repair the damaged project file.</source>
        <translation>Automatikus mentés kikapcsolva: helyezze át vagy javítsa a sérült projektfájlt.</translation>
    </message>
    <message>
        <source>Brown–Conrady, OpenCV convention (normalized, y down)</source>
        <translation>Brown–Conrady, OpenCV-konvenció (normalizált, y lefelé)</translation>
    </message>
    <message>
        <source>Brown–Conrady, photogrammetric convention (mm, y up)</source>
        <translation>Brown–Conrady, fotogrammetriai konvenció (mm, y felfelé)</translation>
    </message>
    <message>
        <source>Building overviews (the scan stays usable meanwhile)…</source>
        <translation>Áttekintő piramisok készítése (a kép közben is használható)…</translation>
    </message>
    <message>
        <source>Calibrated fiducial coordinates (editable; paste from a spreadsheet with Ctrl+V) and measured pixel positions</source>
        <translation>Kalibrált keretjel-koordináták (szerkeszthető; táblázatkezelőből Ctrl+V-vel beilleszthető) és mért pixelhelyek</translation>
    </message>
    <message>
        <source>Calibrated focal length</source>
        <translation>Kalibrált fókusztávolság</translation>
    </message>
    <message>
        <source>Camera</source>
        <translation>Kamera</translation>
    </message>
    <message>
        <source>Camera loaded: {file}</source>
        <translation>Kamera betöltve: {file}</translation>
    </message>
    <message>
        <source>Camera name</source>
        <translation>Kamera neve</translation>
    </message>
    <message>
        <source>Camera name:</source>
        <translation>Kamera neve:</translation>
    </message>
    <message>
        <source>Camera saved: {path}</source>
        <translation>Kamera mentve: {path}</translation>
    </message>
    <message>
        <source>Change transform</source>
        <translation>Transzformáció módosítása</translation>
    </message>
    <message>
        <source>Clear position</source>
        <translation>Hely törlése</translation>
    </message>
    <message>
        <source>Click on the scan to place the selected mark; drag a mark to move it</source>
        <translation>Kattintson a képre a kijelölt keretjel elhelyezéséhez; húzással áthelyezhető</translation>
    </message>
    <message>
        <source>Click to place</source>
        <translation>Kattintásra</translation>
    </message>
    <message>
        <source>Coefficients map</source>
        <translation>Az együtthatók iránya</translation>
    </message>
    <message>
        <source>Delete</source>
        <translation>Törlés</translation>
    </message>
    <message>
        <source>Digital / known EO</source>
        <translation>Digitális / ismert KT</translation>
    </message>
    <message>
        <source>Digital camera: known pixel pitch, no fiducials</source>
        <translation>Digitális kamera: ismert pixelméret, keretjelek nélkül</translation>
    </message>
    <message>
        <source>Digital camera: no fiducials (Digital / known EO tab).</source>
        <translation>Digitális kamera: nincsenek keretjelek (Digitális / ismert KT lap).</translation>
    </message>
    <message>
        <source>Digital camera: {w} × {h} px of {p:g} µm, no fiducials needed.</source>
        <translation>Digitális kamera: {w} × {h} px, {p:g} µm-es pixelek, keretjelek nem kellenek.</translation>
    </message>
    <message>
        <source>Edit calibrated coordinates</source>
        <translation>Kalibrált koordináták szerkesztése</translation>
    </message>
    <message>
        <source>Edit camera</source>
        <translation>Kamera szerkesztése</translation>
    </message>
    <message>
        <source>Edit digital camera / known orientation</source>
        <translation>Digitális kamera / ismert tájékozás szerkesztése</translation>
    </message>
    <message>
        <source>Edit distortion table</source>
        <translation>Elrajzolási táblázat szerkesztése</translation>
    </message>
    <message>
        <source>Fiducials</source>
        <translation>Keretjelek</translation>
    </message>
    <message>
        <source>Full scan</source>
        <translation>Teljes kép</translation>
    </message>
    <message>
        <source>GDAL pixel column: 0 at the left edge of the image</source>
        <translation>GDAL pixeloszlop: 0 a kép bal szélén</translation>
    </message>
    <message>
        <source>GDAL pixel row: 0 at the top edge of the image, growing downwards</source>
        <translation>GDAL pixelsor: 0 a kép felső szélén, lefelé nő</translation>
    </message>
    <message>
        <source>Go to next mark</source>
        <translation>Következő jel</translation>
    </message>
    <message>
        <source>Image coordinates then have their origin at the centre of the pixel array, ξ to the right, η up</source>
        <translation>A képkoordináták kezdőpontja ekkor a pixelmátrix közepe, ξ jobbra, η felfelé</translation>
    </message>
    <message>
        <source>Known exterior orientation (initial value with GCPs; the orientation itself without)</source>
        <translation>Ismert külső tájékozás (illesztőpontokkal kezdőérték, nélkülük maga a tájékozás)</translation>
    </message>
    <message>
        <source>Lens distortion</source>
        <translation>Objektívtorzítás</translation>
    </message>
    <message>
        <source>Library</source>
        <translation>Könyvtár</translation>
    </message>
    <message>
        <source>Line {line}: {column} = {value!r} is not a number.</source>
        <translation>{line}. sor: {column} = {value!r} nem szám.</translation>
    </message>
    <message>
        <source>Load</source>
        <translation>Betöltés</translation>
    </message>
    <message>
        <source>Load camera</source>
        <translation>Kamera betöltése</translation>
    </message>
    <message>
        <source>Loupe</source>
        <translation>Nagyító</translation>
    </message>
    <message>
        <source>Magnify the scan under the cursor in a corner of the canvas</source>
        <translation>A kurzor alatti képrészlet nagyítva a vászon sarkában</translation>
    </message>
    <message>
        <source>Mark</source>
        <translation>Keretjel</translation>
    </message>
    <message>
        <source>Mark id:</source>
        <translation>Keretjel azonosítója:</translation>
    </message>
    <message>
        <source>Mark {id}</source>
        <translation>{id} keretjel</translation>
    </message>
    <message>
        <source>Mark {id}: col {col:g}, row {row:g} px lies outside the scan (0…{w} × 0…{h} px).</source>
        <translation>{id} keretjel: az oszlop {col:g}, sor {row:g} px a szkennelt képen kívül esik (0…{w} × 0…{h} px).</translation>
    </message>
    <message>
        <source>Marks</source>
        <translation>Keretjelek</translation>
    </message>
    <message>
        <source>Mirror ids</source>
        <translation>Jelek tükrözése</translation>
    </message>
    <message>
        <source>Mirror mark ids</source>
        <translation>Keretjel-azonosítók tükrözése</translation>
    </message>
    <message>
        <source>No distortion table</source>
        <translation>Nincs elrajzolási táblázat</translation>
    </message>
    <message>
        <source>Not saved!</source>
        <translation>Nincs mentve!</translation>
    </message>
    <message>
        <source>Open a raw scan</source>
        <translation>Nyers szkennelt kép megnyitása</translation>
    </message>
    <message>
        <source>Open a scan file</source>
        <translation>Képfájl megnyitása</translation>
    </message>
    <message>
        <source>Open the scan first: the pasted col, row are positions on it.</source>
        <translation>Először nyissa meg a szkennelt képet: a beillesztett oszlop, sor értékek azon mért pozíciók.</translation>
    </message>
    <message>
        <source>Overviews built.</source>
        <translation>Az áttekintő piramisok elkészültek.</translation>
    </message>
    <message>
        <source>Overviews not built: {error}</source>
        <translation>Az áttekintő piramisok nem készültek el: {error}</translation>
    </message>
    <message>
        <source>Paste</source>
        <translation>Beillesztés</translation>
    </message>
    <message>
        <source>Paste distortion table</source>
        <translation>Elrajzolási táblázat beillesztése</translation>
    </message>
    <message>
        <source>Paste marks</source>
        <translation>Keretjelek beillesztése</translation>
    </message>
    <message>
        <source>Paste rows "mark, ξ, η" copied from a spreadsheet</source>
        <translation>Táblázatkezelőből másolt „keretjel, ξ, η” sorok beillesztése</translation>
    </message>
    <message>
        <source>Pasted {n} marks: calibrated ξ, η (mm) and measured col, row (px).</source>
        <translation>{n} keretjel beillesztve: kalibrált ξ, η (mm) és mért oszlop, sor (px).</translation>
    </message>
    <message>
        <source>Pasted {n} marks: calibrated ξ, η (mm).</source>
        <translation>{n} keretjel beillesztve: kalibrált ξ, η (mm).</translation>
    </message>
    <message>
        <source>Pasted {n} marks: measured col, row (px).</source>
        <translation>{n} keretjel beillesztve: mért oszlop, sor (px).</translation>
    </message>
    <message>
        <source>Pixel pitch</source>
        <translation>Pixelméret</translation>
    </message>
    <message>
        <source>Place at least 3 fiducials.</source>
        <translation>Helyezzen el legalább 3 keretjelet.</translation>
    </message>
    <message>
        <source>Point of best symmetry (PBS) ξs, ηs</source>
        <translation>Szimmetriapont (PBS) ξs, ηs</translation>
    </message>
    <message>
        <source>Principal point (PPA) ξ0, η0</source>
        <translation>Képfőpont (PPA) ξ0, η0</translation>
    </message>
    <message>
        <source>Principal point col, row</source>
        <translation>Főpont oszlop, sor</translation>
    </message>
    <message>
        <source>Principal point in pixels (else the PPA of the Camera tab, mm from the image centre, η up)</source>
        <translation>Főpont pixelben (különben a Kamera lap PPA-ja, mm a képközéptől, η felfelé)</translation>
    </message>
    <message>
        <source>Projection centre X, Y, Z (m)</source>
        <translation>Vetítési centrum X, Y, Z (m)</translation>
    </message>
    <message>
        <source>Projective (8 parameters)</source>
        <translation>Projektív (8 paraméter)</translation>
    </message>
    <message>
        <source>RMS {rms_um:.1f} µm = {rms_px:.2f} px · {sigma0} · redundancy {red} · scan pixel {pix:.2f} µm</source>
        <translation>RMS {rms_um:.1f} µm = {rms_px:.2f} px · {sigma0} · fölös {red} · pixel {pix:.2f} µm</translation>
    </message>
    <message>
        <source>RMS {rms_um:.1f} µm = {rms_px:.2f} px · σ0 {s0:.1f} µm · redundancy {red} · scan pixel {pix:.2f} µm</source>
        <translation type="obsolete">RMS {rms_um:.1f} µm = {rms_px:.2f} px · σ0 {s0:.1f} µm · fölösmérés {red} · szkennelési pixel {pix:.2f} µm</translation>
    </message>
    <message>
        <source>RPC Ortho</source>
        <translation>RPC Ortho</translation>
    </message>
    <message>
        <source>Radial distortion</source>
        <translation>Radiális elrajzolás</translation>
    </message>
    <message>
        <source>Radial distortion from the calibration report: radius r (mm) and Δr (µm); paste with Ctrl+V</source>
        <translation>Radiális elrajzolás a kalibrálási jegyzőkönyvből: sugár r (mm) és Δr (µm); beillesztés Ctrl+V-vel</translation>
    </message>
    <message>
        <source>Radial table (Camera tab)</source>
        <translation>Radiális táblázat (Kamera lap)</translation>
    </message>
    <message>
        <source>Rasters (*.tif *.tiff *.jpg *.png *.vrt);;All files (*)</source>
        <translation>Raszterek (*.tif *.tiff *.jpg *.png *.vrt);;Minden fájl (*)</translation>
    </message>
    <message>
        <source>Raw scan: a raster layer of the project or a file</source>
        <translation>Nyers szkennelt kép: a projekt egy raszterrétege vagy egy fájl</translation>
    </message>
    <message>
        <source>Redo</source>
        <translation>Újra</translation>
    </message>
    <message>
        <source>Redo (Ctrl+Shift+Z)</source>
        <translation>Újra (Ctrl+Shift+Z)</translation>
    </message>
    <message>
        <source>Remove distortion row</source>
        <translation>Elrajzolási sor törlése</translation>
    </message>
    <message>
        <source>Remove mark</source>
        <translation>Keretjel törlése</translation>
    </message>
    <message>
        <source>Remove row</source>
        <translation>Sor törlése</translation>
    </message>
    <message>
        <source>Rename mark</source>
        <translation>Keretjel átnevezése</translation>
    </message>
    <message>
        <source>Restored {n} fiducials and {m} GCPs from {file}</source>
        <translation>{n} keretjel és {m} illesztőpont visszaállítva innen: {file}</translation>
    </message>
    <message>
        <source>Save</source>
        <translation>Mentés</translation>
    </message>
    <message>
        <source>Save camera</source>
        <translation>Kamera mentése</translation>
    </message>
    <message>
        <source>Saved {file}</source>
        <translation>Mentve: {file}</translation>
    </message>
    <message>
        <source>Scan</source>
        <translation>Kép</translation>
    </message>
    <message>
        <source>Scan rotated by {deg}°</source>
        <translation>elforgatás {deg}°</translation>
    </message>
    <message>
        <source>Scan rotated by {deg}° and mirrored</source>
        <translation>elforgatás {deg}°, tükrözve</translation>
    </message>
    <message>
        <source>Sensor height (mm): the pitch is height / image rows</source>
        <translation>Érzékelő magassága (mm): a pixelméret = magasság / képsorok száma</translation>
    </message>
    <message>
        <source>Sensor size</source>
        <translation>Érzékelőméret</translation>
    </message>
    <message>
        <source>Sensor width (mm): the pitch is width / image columns</source>
        <translation>Érzékelő szélessége (mm): a pixelméret = szélesség / képoszlopok száma</translation>
    </message>
    <message>
        <source>Similarity (4 parameters)</source>
        <translation>Hasonlósági (4 paraméter)</translation>
    </message>
    <message>
        <source>Size of one pixel of the sensor (square pixels)</source>
        <translation>Az érzékelő egy pixelének mérete (négyzetes pixelek)</translation>
    </message>
    <message>
        <source>Table is ideal − measured (inverted sign)</source>
        <translation>A táblázat ideális − mért (fordított előjel)</translation>
    </message>
    <message>
        <source>Table is measured − ideal, positive outward</source>
        <translation>A táblázat mért − ideális, kifelé pozitív</translation>
    </message>
    <message>
        <source>The camera file cannot be read: {error}</source>
        <translation type="obsolete">A kamerafájl nem olvasható: {error}</translation>
    </message>
    <message>
        <source>The camera file {file} was not loaded: {error}</source>
        <translation>A(z) {file} kamerafájl nem lett betöltve: {error}</translation>
    </message>
    <message>
        <source>The camera was not saved: {error}</source>
        <translation>A kamera nem lett mentve: {error}</translation>
    </message>
    <message>
        <source>The clipboard holds no rows of mark, ξ (mm), η (mm).</source>
        <translation>A vágólapon nincsenek „keretjel, ξ (mm), η (mm)” sorok.</translation>
    </message>
    <message>
        <source>The clipboard holds no rows of r (mm), Δr (µm).</source>
        <translation>A vágólapon nincsenek „r (mm), Δr (µm)” sorok.</translation>
    </message>
    <message>
        <source>The fiducial layout is not symmetric: set the ids by hand.</source>
        <translation>A keretjelek elrendezése nem szimmetrikus: adja meg kézzel az azonosítókat.</translation>
    </message>
    <message>
        <source>The file cannot be opened as a raster: {path}</source>
        <translation>A fájl nem nyitható meg raszterként: {path}</translation>
    </message>
    <message>
        <source>The header names ξ without η (or col without row): give both.</source>
        <translation>A fejlécben ξ szerepel η nélkül (vagy oszlop sor nélkül): adja meg mindkettőt.</translation>
    </message>
    <message>
        <source>The header {header!r} names no column the marks table knows: use id, ξ (xi, x_mm), η (eta, y_mm) and/or col, row (px).</source>
        <translation>A(z) {header!r} fejléc egyetlen ismert oszlopot sem nevez meg: használja az id, ξ (xi, x_mm), η (eta, y_mm) és/vagy col, row (px) neveket.</translation>
    </message>
    <message>
        <source>The marks were identified on a turned scan: give every measured position the id of the mark 90° clockwise from it (press again for 180°, 270°)</source>
        <translation>A keretjeleket elforgatott képen azonosította: minden mért hely a tőle 90°-kal az óramutató irányában lévő keretjel azonosítóját kapja (újabb kattintás: 180°, 270°)</translation>
    </message>
    <message>
        <source>The project file beside the scan cannot be read and was left untouched: {error}</source>
        <translation>A kép melletti projektfájl nem olvasható, változatlanul hagytuk: {error}</translation>
    </message>
    <message>
        <source>The scan is mirrored: swap the ids of the marks left and right of the η axis</source>
        <translation>A kép tükrözött: az η tengelytől balra és jobbra lévő keretjelek azonosítóinak cseréje</translation>
    </message>
    <message>
        <source>To paste measured positions, start the text with a header row such as id,col,row.</source>
        <translation>Mért pozíciók beillesztéséhez kezdje a szöveget egy fejléccel, például id,col,row.</translation>
    </message>
    <message>
        <source>Transform</source>
        <translation>Transzformáció</translation>
    </message>
    <message>
        <source>Turn ids 90°</source>
        <translation>Jelek forgatása 90°</translation>
    </message>
    <message>
        <source>Turn mark ids</source>
        <translation>Keretjel-azonosítók forgatása</translation>
    </message>
    <message>
        <source>Undo</source>
        <translation>Visszavonás</translation>
    </message>
    <message>
        <source>Undo (Ctrl+Z)</source>
        <translation>Visszavonás (Ctrl+Z)</translation>
    </message>
    <message>
        <source>X in the project CRS (m)</source>
        <translation>X a projekt koordináta-rendszerében (m)</translation>
    </message>
    <message>
        <source>Y in the project CRS (m)</source>
        <translation>Y a projekt koordináta-rendszerében (m)</translation>
    </message>
    <message>
        <source>Z: height in the GCPs' height system (m)</source>
        <translation>Z: magasság az illesztőpontok magassági rendszerében (m)</translation>
    </message>
    <message>
        <source>Zoom to the predicted position of the next unplaced mark</source>
        <translation>Nagyítás a következő, még el nem helyezett keretjel várható helyére</translation>
    </message>
    <message>
        <source>angle 1</source>
        <translation>1. szög</translation>
    </message>
    <message>
        <source>angle 2</source>
        <translation>2. szög</translation>
    </message>
    <message>
        <source>angle 3</source>
        <translation>3. szög</translation>
    </message>
    <message>
        <source>another mark</source>
        <translation>még egy keretjelet</translation>
    </message>
    <message>
        <source>col (px)</source>
        <translation>oszlop (px)</translation>
    </message>
    <message>
        <source>fit RMS {rms:.2f} µm</source>
        <translation>illesztés RMS {rms:.2f} µm</translation>
    </message>
    <message>
        <source>fit residual (µm)</source>
        <translation>illesztési eltérés (µm)</translation>
    </message>
    <message>
        <source>ideal → observed (distortion: OpenCV, Agisoft)</source>
        <translation>ideális → mért (torzítás: OpenCV, Agisoft)</translation>
    </message>
    <message>
        <source>k1 (OpenCV: unitless; photogrammetric: mm⁻²)</source>
        <translation>k1 (OpenCV: mértékegység nélkül; fotogrammetriai: mm⁻²)</translation>
    </message>
    <message>
        <source>k1, k2, k3</source>
        <translation>k1, k2, k3</translation>
    </message>
    <message>
        <source>k2 (OpenCV: unitless; photogrammetric: mm⁻⁴)</source>
        <translation>k2 (OpenCV: mértékegység nélkül; fotogrammetriai: mm⁻⁴)</translation>
    </message>
    <message>
        <source>k3 (OpenCV: unitless; photogrammetric: mm⁻⁶)</source>
        <translation>k3 (OpenCV: mértékegység nélkül; fotogrammetriai: mm⁻⁶)</translation>
    </message>
    <message>
        <source>observed → ideal (correction: Australis)</source>
        <translation>mért → ideális (javítás: Australis)</translation>
    </message>
    <message>
        <source>p1 (OpenCV: unitless; photogrammetric P1: mm⁻¹)</source>
        <translation>p1 (OpenCV: mértékegység nélkül; fotogrammetriai P1: mm⁻¹)</translation>
    </message>
    <message>
        <source>p1, p2</source>
        <translation>p1, p2</translation>
    </message>
    <message>
        <source>p2 (OpenCV: unitless; photogrammetric P2: mm⁻¹)</source>
        <translation>p2 (OpenCV: mértékegység nélkül; fotogrammetriai P2: mm⁻¹)</translation>
    </message>
    <message>
        <source>pitch</source>
        <translation>bólintás</translation>
    </message>
    <message>
        <source>r (mm)</source>
        <translation>r (mm)</translation>
    </message>
    <message>
        <source>r (mm) →  Δr (µm) ↑</source>
        <translation>r (mm) →  Δr (µm) ↑</translation>
    </message>
    <message>
        <source>roll</source>
        <translation>orsózás</translation>
    </message>
    <message>
        <source>row (px)</source>
        <translation>sor (px)</translation>
    </message>
    <message>
        <source>sensor_size_mm: the dock takes the pixel pitch; give pixel_size_um (µm) instead.</source>
        <translation type="obsolete">sensor_size_mm: a panel a pixelméretet kéri; adja meg helyette a pixel_size_um értéket (µm).</translation>
    </message>
    <message>
        <source>vη (µm)</source>
        <translation>vη (µm)</translation>
    </message>
    <message>
        <source>vξ (µm)</source>
        <translation>vξ (µm)</translation>
    </message>
    <message>
        <source>yaw</source>
        <translation>irányszög</translation>
    </message>
    <message>
        <source>yaw, pitch, roll (GNSS/IMU, from true north)</source>
        <translation>irányszög, bólintás, orsózás (GNSS/IMU)</translation>
    </message>
    <message>
        <source>{field} is not a number: {text}</source>
        <translation>{field} nem szám: {text}</translation>
    </message>
    <message>
        <source>{what} must be a finite number, not {value!r}.</source>
        <translation>{what}: véges számnak kell lennie, nem {value!r}.</translation>
    </message>
    <message>
        <source>{what}: ξ = {xi:g} mm, η = {eta:g} mm lies outside the film (|ξ|, |η| ≤ {limit:g} mm). Pixel positions (col, row) are not calibrated coordinates.</source>
        <translation>{what}: ξ = {xi:g} mm, η = {eta:g} mm a filmen kívül esik (|ξ|, |η| ≤ {limit:g} mm). A pixelpozíciók (oszlop, sor) nem kalibrált koordináták.</translation>
    </message>
    <message>
        <source>|v| (px)</source>
        <translation>|v| (px)</translation>
    </message>
    <message>
        <source>Δr (µm)</source>
        <translation>Δr (µm)</translation>
    </message>
    <message>
        <source>η (mm)</source>
        <translation>η (mm)</translation>
    </message>
    <message>
        <source>κ</source>
        <translation>κ</translation>
    </message>
    <message>
        <source>κ (or roll) in degrees</source>
        <translation>κ (vagy orsózás) fokban</translation>
    </message>
    <message>
        <source>ξ (mm)</source>
        <translation>ξ (mm)</translation>
    </message>
    <message>
        <source>φ</source>
        <translation>φ</translation>
    </message>
    <message>
        <source>φ (or pitch) in degrees</source>
        <translation>φ (vagy bólintás) fokban</translation>
    </message>
    <message>
        <source>φ, ω, κ: R = Rφ·Rω·Rκ about the grid axes</source>
        <translation>φ, ω, κ: R = Rφ·Rω·Rκ (vetületi tengelyek)</translation>
    </message>
    <message>
        <source>ω</source>
        <translation>ω</translation>
    </message>
    <message>
        <source>ω (or yaw) in degrees</source>
        <translation>ω (vagy irányszög) fokban</translation>
    </message>
    <message>
        <source>ω, φ, κ: R = Rω·Rφ·Rκ about the grid axes</source>
        <translation>ω, φ, κ: R = Rω·Rφ·Rκ (vetületi tengelyek)</translation>
    </message>
    <message>
        <source>…</source>
        <translation>…</translation>
    </message>
    <message>
        <source>PBS ξs, ηs</source>
        <translation>PBS ξs, ηs</translation>
    </message>
    <message>
        <source>PPA ξ0, η0</source>
        <translation>PPA ξ0, η0</translation>
    </message>
    <message>
        <source>Principal point of autocollimation (PPA) ξ0, η0 from the calibration report, mm</source>
        <translation>Az autokollimációs képfőpont (PPA) ξ0, η0 a kalibrálási jegyzőkönyvből, mm</translation>
    </message>
    <message>
        <source>Principal point of best symmetry (PBS) ξs, ηs from the calibration report, mm: the centre of the radial distortion</source>
        <translation>A legjobb szimmetria pontja (PBS) ξs, ηs a kalibrálási jegyzőkönyvből, mm: a radiális elrajzolás középpontja</translation>
    </message>
    <message>
        <source>Δr = ideal − measured (inverted)</source>
        <translation>Δr = ideális − mért (fordított)</translation>
    </message>
    <message>
        <source>Δr = measured − ideal (+ outward)</source>
        <translation>Δr = mért − ideális (+ kifelé)</translation>
    </message>
    <message>
        <source>measured − ideal (+ outward)</source>
        <translation>mért − ideális (+ kifelé)</translation>
    </message>
    <message>
        <source>ideal − measured (inverted)</source>
        <translation>ideális − mért (fordított)</translation>
    </message>
    <message>
        <source>Δr table</source>
        <translation>Δr táblázat</translation>
    </message>
    <message>
        <source>Radial distortion table from the calibration report: which difference its Δr gives</source>
        <translation>A kalibrálási jegyzőkönyv radiális elrajzolási táblázata: melyik különbséget adja meg a Δr</translation>
    </message>
    <message>
        <source>Transform from scan pixels to the camera's film coordinates (interior orientation)</source>
        <translation>Transzformáció a szkennelt kép pixeleiből a kamera filmkoordinátáiba (belső tájékozás)</translation>
    </message>
    <message>
        <source>Digital camera (no fiducials)</source>
        <translation>Digitális kamera (keretjelek nélkül)</translation>
    </message>
    <message>
        <source>Digital camera: known pixel pitch, no fiducials. Image coordinates then have their origin at the centre of the pixel array, ξ to the right, η up</source>
        <translation>Digitális kamera: ismert pixelméret, keretjelek nélkül. A képkoordináták kezdőpontja ekkor a pixelmátrix közepe, ξ jobbra, η felfelé</translation>
    </message>
    <message>
        <source>Known exterior orientation</source>
        <translation>Ismert külső tájékozás</translation>
    </message>
    <message>
        <source>Principal point in pixels</source>
        <translation>Képfőpont pixelben</translation>
    </message>
    <message>
        <source>The camera was not saved: {name} is in the library already.</source>
        <translation>A kamera nem lett mentve: {name} már szerepel a könyvtárban.</translation>
    </message>
    <message>
        <source>The library already has a camera {name}. Replace it? (The old file is kept as .bak.)</source>
        <translation>A könyvtárban már van {name} nevű kamera. Lecseréli? (A régi fájl .bak néven megmarad.)</translation>
    </message>
    <message>
        <source>A click within 20 px of a mark places it at the mark's centre (sub-pixel)</source>
        <translation>A jeltől legfeljebb 20 px-re kattintva a jel a középpontjára kerül (pixel alatti pontossággal)</translation>
    </message>
    <message>
        <source>Change mark kind</source>
        <translation>Jeltípus módosítása</translation>
    </message>
    <message>
        <source>Choose the camera's mark kind, or place one mark by hand first.</source>
        <translation>Válassza ki a kamera keretjeleinek típusát, vagy előbb helyezzen el egy jelet kézzel.</translation>
    </message>
    <message>
        <source>Circle with dot</source>
        <translation>Kör ponttal</translation>
    </message>
    <message>
        <source>Cross</source>
        <translation>Kereszt</translation>
    </message>
    <message>
        <source>Detect marks</source>
        <translation>Jelek felismerése</translation>
    </message>
    <message>
        <source>Detect marks: {error}</source>
        <translation>Jelek felismerése: {error}</translation>
    </message>
    <message>
        <source>Detected {n} of {total} marks.</source>
        <translation>{total} jelből {n} felismerve.</translation>
    </message>
    <message>
        <source>Dot</source>
        <translation>Pont</translation>
    </message>
    <message>
        <source>Find all the camera's marks on this scan (undoable); doubtful marks are flagged, not placed</source>
        <translation>A kamera összes keretjelének megkeresése ezen a szkennelt képen (visszavonható); a kétes jeleket megjelöli, nem helyezi el</translation>
    </message>
    <message>
        <source>Flagged, not placed — place them by hand: {marks}</source>
        <translation>Megjelölve, nem elhelyezve — helyezze el őket kézzel: {marks}</translation>
    </message>
    <message>
        <source>Not snapped ({reason}): placed where clicked.</source>
        <translation>Nincs illesztés ({reason}): a kattintás helyére került.</translation>
    </message>
    <message>
        <source>Not snapped: {error}</source>
        <translation>Nincs illesztés: {error}</translation>
    </message>
    <message>
        <source>Open a scan first.</source>
        <translation>Előbb nyisson meg egy szkennelt képet.</translation>
    </message>
    <message>
        <source>Ring with cross</source>
        <translation>Gyűrű kereszttel</translation>
    </message>
    <message>
        <source>Snap to mark</source>
        <translation>Illesztés a jelre</translation>
    </message>
    <message>
        <source>Snapped to the mark's centre ({moved:.1f} px from the click).</source>
        <translation>A jel középpontjára illesztve (a kattintástól {moved:.1f} px-re).</translation>
    </message>
    <message>
        <source>The camera needs at least 3 calibrated fiducials (ξ, η) to detect marks.</source>
        <translation>A jelek felismeréséhez a kamerának legalább 3 kalibrált keretjel kell (ξ, η).</translation>
    </message>
    <message>
        <source>The camera's fiducial mark, stored with the camera: its kind and size (mm)</source>
        <translation>A kamera keretjele a kamerával tárolva: típusa és mérete (mm)</translation>
    </message>
    <message>
        <source>The layout looks the same turned or mirrored: check the ids (Turn / Mirror ids).</source>
        <translation>Az elrendezés elforgatva vagy tükrözve ugyanolyan: ellenőrizze az azonosítókat (azonosítók forgatása / tükrözése).</translation>
    </message>
    <message>
        <source>The mark's size: span of a cross, diameter of a dot or ring</source>
        <translation>A jel mérete: a kereszt fesztávja, a pont vagy gyűrű átmérője</translation>
    </message>
    <message>
        <source>Unknown (by symmetry)</source>
        <translation>Ismeretlen (szimm.)</translation>
    </message>
</context>
<context>
    <name>GcpDock</name>
    <message>
        <source>An RPC Ortho task is already running.</source>
        <translation>Már fut egy RPC Ortho feladat.</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Mégse</translation>
    </message>
    <message>
        <source>Change GCP CRS</source>
        <translation>Illesztőpontok koordináta-rendszerének módosítása</translation>
    </message>
    <message>
        <source>Check</source>
        <translation>Ellenőrző</translation>
    </message>
    <message>
        <source>Click on the main map canvas to give the ground coordinates of the selected GCP (M)</source>
        <translation>Kattintson a fő térképvásznon a kijelölt illesztőpont terepi koordinátáinak megadásához (M)</translation>
    </message>
    <message>
        <source>Click on the scan to add a GCP or place the selected one (S)</source>
        <translation>Kattintson a képre új illesztőpont felvételéhez vagy a kijelölt elhelyezéséhez (S)</translation>
    </message>
    <message>
        <source>Correction of the RPC: shift (≥ 1 GCP), shift and drift (≥ 2), affine (≥ 3)</source>
        <translation>Az RPC javítása: eltolás (≥ 1 illesztőpont), eltolás és sodródás (≥ 2), affin (≥ 3)</translation>
    </message>
    <message>
        <source>DEM {name}</source>
        <translation>DEM {name}</translation>
    </message>
    <message>
        <source>Delete</source>
        <translation>Törlés</translation>
    </message>
    <message>
        <source>Delete the selected GCP (Del)</source>
        <translation>A kijelölt illesztőpont törlése (Del)</translation>
    </message>
    <message>
        <source>Delete {id}</source>
        <translation>{id} törlése</translation>
    </message>
    <message>
        <source>Edit GCP</source>
        <translation>Illesztőpont szerkesztése</translation>
    </message>
    <message>
        <source>Export GCPs</source>
        <translation>Illesztőpontok exportálása</translation>
    </message>
    <message>
        <source>Export GCPs to a Georeferencer .points file or a CSV file</source>
        <translation>Illesztőpontok exportálása Georeferáló .points vagy CSV fájlba</translation>
    </message>
    <message>
        <source>Exported {n} GCPs to {path}</source>
        <translation>{n} illesztőpont exportálva ide: {path}</translation>
    </message>
    <message>
        <source>Export…</source>
        <translation>Exportálás…</translation>
    </message>
    <message>
        <source>GCP coordinates CRS</source>
        <translation>Illesztőpontok koordináta-rendszere</translation>
    </message>
    <message>
        <source>GCP file</source>
        <translation>pontfájl</translation>
    </message>
    <message>
        <source>GCP files (*.points *.csv);;All files (*)</source>
        <translation>Illesztőpont-fájlok (*.points *.csv);;Minden fájl (*)</translation>
    </message>
    <message>
        <source>GCP id: double-click to rename</source>
        <translation>Illesztőpont-azonosító: dupla kattintással átnevezhető</translation>
    </message>
    <message>
        <source>GCP {id} cannot be transformed from {src} to {dst}</source>
        <translation>A(z) {id} illesztőpont nem transzformálható a(z) {src} rendszerből a(z) {dst} rendszerbe</translation>
    </message>
    <message>
        <source>GCPs not exported: {error}</source>
        <translation>Az illesztőpontok exportálása sikertelen: {error}</translation>
    </message>
    <message>
        <source>GCPs: type coordinates into the cells; pixel positions are GDAL col, row (origin at the top-left corner)</source>
        <translation>Illesztőpontok: a koordináták a cellákba írhatók; a pixelhelyek GDAL oszlop, sor (kezdőpont a bal felső sarok)</translation>
    </message>
    <message>
        <source>Generate RPC VRT</source>
        <translation>RPC VRT készítése</translation>
    </message>
    <message>
        <source>Generate the RPC VRT first: Orthorectify needs the raster with RPCs.</source>
        <translation>Először készítse el az RPC VRT-t: az ortorektifikáláshoz RPC-s raszter kell.</translation>
    </message>
    <message>
        <source>Geoid of orthometric heights: a grid (egm96_15.gtx) or a vertical CRS</source>
        <translation>Az ortometrikus magasságok geoidja: rácsfájl (egm96_15.gtx) vagy magassági koordináta-rendszer</translation>
    </message>
    <message>
        <source>Georeferencer points (*.points);;CSV (*.csv)</source>
        <translation>Georeferáló pontfájl (*.points);;CSV (*.csv)</translation>
    </message>
    <message>
        <source>Ground control</source>
        <translation>Illesztőpontok</translation>
    </message>
    <message>
        <source>Id</source>
        <translation>Azonosító</translation>
    </message>
    <message>
        <source>Import GCPs</source>
        <translation>Illesztőpontok importálása</translation>
    </message>
    <message>
        <source>Import GCPs from a Georeferencer .points file or a CSV file</source>
        <translation>Illesztőpontok importálása Georeferáló .points vagy CSV fájlból</translation>
    </message>
    <message>
        <source>Import…</source>
        <translation>Importálás…</translation>
    </message>
    <message>
        <source>Kept in its own CRS {crs}: x {x}, y {y}; it cannot be transformed into the dock's CRS.</source>
        <translation>Saját koordináta-rendszerében ({crs}) tárolva: x {x}, y {y}; nem transzformálható a panel koordináta-rendszerébe.</translation>
    </message>
    <message>
        <source>Kept in its own CRS {crs}: x {x}, y {y}; shown here in the dock's CRS. Typing X or Y stores the point in the dock's CRS.</source>
        <translation>Saját koordináta-rendszerében ({crs}) tárolva: x {x}, y {y}; itt a panel koordináta-rendszerében látható. Ha X-et vagy Y-t beírja, a pont a panel koordináta-rendszerében tárolódik.</translation>
    </message>
    <message>
        <source>Loupe</source>
        <translation>Nagyító</translation>
    </message>
    <message>
        <source>Magnify the scan under the cursor in a corner of the canvas</source>
        <translation>A kurzor alatti képrészlet nagyítva a vászon sarkában</translation>
    </message>
    <message>
        <source>Move GCP</source>
        <translation>Illesztőpont áthelyezése</translation>
    </message>
    <message>
        <source>New id of {id}:</source>
        <translation>{id} új azonosítója:</translation>
    </message>
    <message>
        <source>Nothing to export: open a scan and place GCPs first.</source>
        <translation>Nincs mit exportálni: előbb nyisson meg egy szkennelt képet, és helyezzen el illesztőpontokat.</translation>
    </message>
    <message>
        <source>Open a scan first.</source>
        <translation>Először nyisson meg egy szkennelt képet.</translation>
    </message>
    <message>
        <source>Open the scan in the Fiducials dock.</source>
        <translation>Nyissa meg a képet a Keretjelek panelen.</translation>
    </message>
    <message>
        <source>Original order</source>
        <translation>Eredeti sorrend</translation>
    </message>
    <message>
        <source>Orthorectify</source>
        <translation>Ortorektifikálás</translation>
    </message>
    <message>
        <source>Pick on map</source>
        <translation>Kijelölés a térképen</translation>
    </message>
    <message>
        <source>Pick on scan</source>
        <translation>Kijelölés a képen</translation>
    </message>
    <message>
        <source>Place GCP on map</source>
        <translation>Illesztőpont elhelyezése a térképen</translation>
    </message>
    <message>
        <source>Place GCP on scan</source>
        <translation>Illesztőpont elhelyezése a képen</translation>
    </message>
    <message>
        <source>Place GCPs (pixel, ground and height): the RPC's residuals show from the first one.</source>
        <translation>Helyezzen el illesztőpontokat (képpont, terep és magasság): az RPC maradék ellentmondásai már az elsőtől látszanak.</translation>
    </message>
    <message>
        <source>Place at least 3 GCPs.</source>
        <translation>Helyezzen el legalább 3 illesztőpontot.</translation>
    </message>
    <message>
        <source>RMS {px:.2f} px · {um:.1f} µm · {m:.3f} m on {n} GCPs · scale 1:{scale:.0f} · {sigma0}</source>
        <translation>RMS {px:.2f} px · {um:.1f} µm · {m:.3f} m, {n} illesztőponton · méretarány 1:{scale:.0f} · {sigma0}</translation>
    </message>
    <message>
        <source>RMS {px:.2f} px · {um:.1f} µm · {m:.3f} m on {n} GCPs · scale 1:{scale:.0f} · σ0 {s0:.1f} µm</source>
        <translation type="obsolete">RMS {px:.2f} px · {um:.1f} µm · {m:.3f} m, {n} illesztőponton · méretarány 1:{scale:.0f} · σ0 {s0:.1f} µm</translation>
    </message>
    <message>
        <source>RPC Ortho</source>
        <translation>RPC Ortho</translation>
    </message>
    <message>
        <source>RPC as given: RMS {px:.2f} px ({m:.2f} m) on {n} GCPs</source>
        <translation>Az eredeti RPC: RMS {px:.2f} px ({m:.2f} m) {n} illesztőponton</translation>
    </message>
    <message>
        <source>Recenter on {id}</source>
        <translation>Középre: {id}</translation>
    </message>
    <message>
        <source>Redo</source>
        <translation>Újra</translation>
    </message>
    <message>
        <source>Redo (Ctrl+Shift+Z)</source>
        <translation>Újra (Ctrl+Shift+Z)</translation>
    </message>
    <message>
        <source>Refine RPC</source>
        <translation>RPC pontosítása</translation>
    </message>
    <message>
        <source>Rename GCP</source>
        <translation>Illesztőpont átnevezése</translation>
    </message>
    <message>
        <source>Rename {id}…</source>
        <translation>{id} átnevezése…</translation>
    </message>
    <message>
        <source>Residual on the ground along X (east), m: computed − measured (as |v|)</source>
        <translation>Terepi maradék ellentmondás X (kelet) irányban, m: számított − mért (mint |v|)</translation>
    </message>
    <message>
        <source>Residual on the ground along Y (north), m: computed − measured (as |v|)</source>
        <translation>Terepi maradék ellentmondás Y (észak) irányban, m: számított − mért (mint |v|)</translation>
    </message>
    <message>
        <source>Saved {file}</source>
        <translation>Mentve: {file}</translation>
    </message>
    <message>
        <source>Scan {name}: {w} × {h} px</source>
        <translation>Kép: {name}, {w} × {h} px</translation>
    </message>
    <message>
        <source>The GCP file cannot be read: {error}</source>
        <translation>Az illesztőpont-fájl nem olvasható: {error}</translation>
    </message>
    <message>
        <source>The Processing algorithm {id} is not available; enable the RPC Ortho provider.</source>
        <translation>A(z) {id} Feldolgozás algoritmus nem érhető el; kapcsolja be az RPC Ortho szolgáltatót.</translation>
    </message>
    <message>
        <source>The id {id} is taken by another GCP.</source>
        <translation>A(z) {id} azonosítót már egy másik illesztőpont használja.</translation>
    </message>
    <message>
        <source>Undo</source>
        <translation>Visszavonás</translation>
    </message>
    <message>
        <source>Undo (Ctrl+Z)</source>
        <translation>Visszavonás (Ctrl+Z)</translation>
    </message>
    <message>
        <source>Use</source>
        <translation>Használat</translation>
    </message>
    <message>
        <source>WARNING: the flat frame misplaces this photo by up to {m:.2f} m = {gsd:.2f} GSD</source>
        <translation>FIGYELEM: a sík vetületi rendszer ezt a képet legfeljebb {m:.2f} m = {gsd:.2f} GSD hibával helyezi el</translation>
    </message>
    <message>
        <source>What the GCP heights are; RPC heights are ellipsoidal</source>
        <translation>Milyen magasságok az illesztőpontokéi; az RPC magasságai ellipszoidiak</translation>
    </message>
    <message>
        <source>Write the refined RPC as &lt;scene&gt;_refined.vrt with its report</source>
        <translation>A pontosított RPC kiírása &lt;kép&gt;_refined.vrt néven, jelentéssel</translation>
    </message>
    <message>
        <source>X (m)</source>
        <translation>X (m)</translation>
    </message>
    <message>
        <source>Y (m)</source>
        <translation>Y (m)</translation>
    </message>
    <message>
        <source>Z (m)</source>
        <translation>Z (m)</translation>
    </message>
    <message>
        <source>Z from DEM</source>
        <translation>Z a DEM-ből</translation>
    </message>
    <message>
        <source>Z source</source>
        <translation>Z forrása</translation>
    </message>
    <message>
        <source>Zoom to {id}</source>
        <translation>Nagyítás ide: {id}</translation>
    </message>
    <message>
        <source>a 4th GCP</source>
        <translation>egy 4. illesztőpontot</translation>
    </message>
    <message>
        <source>affine</source>
        <translation>affin</translation>
    </message>
    <message>
        <source>cancelled or stopped without a message (see the log)</source>
        <translation>megszakítva vagy üzenet nélkül leállt (lásd a naplót)</translation>
    </message>
    <message>
        <source>check points RMS {m:.3f} m</source>
        <translation>ellenőrző pontok RMS {m:.3f} m</translation>
    </message>
    <message>
        <source>check points RMS {px:.2f} px ({m:.2f} m)</source>
        <translation>ellenőrző pontok RMS {px:.2f} px ({m:.2f} m)</translation>
    </message>
    <message>
        <source>col (px)</source>
        <translation>oszlop (px)</translation>
    </message>
    <message>
        <source>dX (m)</source>
        <translation>dX (m)</translation>
    </message>
    <message>
        <source>dY (m)</source>
        <translation>dY (m)</translation>
    </message>
    <message>
        <source>ellipsoidal heights</source>
        <translation>ellipszoidi magasságok</translation>
    </message>
    <message>
        <source>expected</source>
        <translation>várható</translation>
    </message>
    <message>
        <source>leave-one-out RMS {px:.2f} px ({m:.2f} m)</source>
        <translation>egy-pont-kihagyásos RMS {px:.2f} px ({m:.2f} m)</translation>
    </message>
    <message>
        <source>not refined: {error}</source>
        <translation>nincs pontosítva: {error}</translation>
    </message>
    <message>
        <source>not used (outside the image or the RPC's validity box): {ids}</source>
        <translation>nincs felhasználva (a képen vagy az RPC érvényességi tartományán kívül): {ids}</translation>
    </message>
    <message>
        <source>orthometric heights</source>
        <translation>ortometrikus magasságok</translation>
    </message>
    <message>
        <source>refined ({model}): RMS {px:.2f} px</source>
        <translation>pontosítva ({model}): RMS {px:.2f} px</translation>
    </message>
    <message>
        <source>row (px)</source>
        <translation>sor (px)</translation>
    </message>
    <message>
        <source>shift</source>
        <translation>eltolás</translation>
    </message>
    <message>
        <source>shift and drift</source>
        <translation>eltolás és sodródás</translation>
    </message>
    <message>
        <source>suspect: {ids}</source>
        <translation>gyanús: {ids}</translation>
    </message>
    <message>
        <source>typed</source>
        <translation>beírt</translation>
    </message>
    <message>
        <source>{id} cancelled: {reason}</source>
        <translation>{id} megszakítva: {reason}</translation>
    </message>
    <message>
        <source>{id} failed: {reason}</source>
        <translation>{id} sikertelen: {reason}</translation>
    </message>
    <message>
        <source>{id} finished.</source>
        <translation>{id} befejeződött.</translation>
    </message>
    <message>
        <source>{path} exists and was not written by RPC Ortho for this project: it was left untouched. Rename or move it, then press again.</source>
        <translation>{path} már létezik, és nem az RPC Ortho írta ehhez a projekthez: érintetlen maradt. Nevezze át vagy helyezze át, majd nyomja meg újra.</translation>
    </message>
    <message>
        <source>|v| (m)</source>
        <translation>|v| (m)</translation>
    </message>
    <message>
        <source>|v| (px)</source>
        <translation>|v| (px)</translation>
    </message>
    <message>
        <source>σ0 {s0:.2f} px</source>
        <translation>σ0 {s0:.2f} px</translation>
    </message>
    <message>
        <source>The coordinate reference system of the GCPs' X, Y (the project's object CRS)</source>
        <translation>Az illesztőpontok X, Y koordinátáinak vonatkozási rendszere (a projekt tárgykoordináta-rendszere)</translation>
    </message>
    <message>
        <source>GCPs</source>
        <translation>Illesztőpontok</translation>
    </message>
    <message>
        <source>Proposed GCPs</source>
        <translation>Javasolt pontok</translation>
    </message>
    <message>
        <source>GCP CRS</source>
        <translation>Pontok KR</translation>
    </message>
    <message>
        <source>Report written: {path}</source>
        <translation>A jelentés elkészült: {path}</translation>
    </message>
    <message>
        <source>Report: {path}</source>
        <translation>Jelentés: {path}</translation>
    </message>
    <message>
        <source>Show report</source>
        <translation>Jelentés megjelenítése</translation>
    </message>
    <message>
        <source>Link to the map: the scan and the main map follow each other</source>
        <translation>Kapcsolás a térképhez: a kép és a fő térkép követi egymást</translation>
    </message>
</context>
<context>
    <name>GcpProposals</name>
    <message>
        <source>A georeferenced orthophoto in a projected CRS (any era) to match the scan against</source>
        <translation>Georeferált ortofotó vetületi koordináta-rendszerben (bármely korból), amelyhez a képet illesztjük</translation>
    </message>
    <message>
        <source>Accept</source>
        <translation>Elfogadás</translation>
    </message>
    <message>
        <source>Accept all</source>
        <translation>Összes elfogadása</translation>
    </message>
    <message>
        <source>Accept proposed GCPs</source>
        <translation>Javasolt illesztőpontok elfogadása</translation>
    </message>
    <message>
        <source>Cancel</source>
        <translation>Mégse</translation>
    </message>
    <message>
        <source>Choose the DEM (Z from DEM): the proposed GCPs take their Z from it.</source>
        <translation>Válassza ki a domborzatmodellt (Z a domborzatmodellből): a javasolt illesztőpontok Z értéke onnan származik.</translation>
    </message>
    <message>
        <source>Choose the reference orthophoto layer to match the scan against.</source>
        <translation>Válassza ki a referencia-ortofotó réteget, amelyhez a képet illeszteni kell.</translation>
    </message>
    <message>
        <source>Find more GCPs</source>
        <translation>További illesztőpontok keresése</translation>
    </message>
    <message>
        <source>Find more GCPs cancelled: nothing was proposed.</source>
        <translation>A további illesztőpontok keresése megszakítva: nincs javaslat.</translation>
    </message>
    <message>
        <source>Find more GCPs failed: {error}</source>
        <translation>A további illesztőpontok keresése nem sikerült: {error}</translation>
    </message>
    <message>
        <source>Find more GCPs is already running.</source>
        <translation>A további illesztőpontok keresése már fut.</translation>
    </message>
    <message>
        <source>Find more GCPs needs the orientation: place at least 3 GCPs (and the fiducials) first.</source>
        <translation>A további illesztőpontok kereséséhez tájékozás kell: előbb helyezzen el legalább 3 illesztőpontot (és a keretjeleket).</translation>
    </message>
    <message>
        <source>Find more GCPs stopped without a message.</source>
        <translation>A további illesztőpontok keresése üzenet nélkül leállt.</translation>
    </message>
    <message>
        <source>Find more GCPs: {n} proposals from {features} candidate points ({matched} matched, {n} consistent with the model, RMS {rms} px). Review them: accept or reject.</source>
        <translation>További illesztőpontok: {n} javaslat {features} jelölt pontból ({matched} illesztve, {n} összhangban a modellel, RMS {rms} px). Nézze át őket: fogadja el vagy vesse el.</translation>
    </message>
    <message>
        <source>Finding more GCPs</source>
        <translation>További illesztőpontok keresése</translation>
    </message>
    <message>
        <source>Id</source>
        <translation>Azonosító</translation>
    </message>
    <message>
        <source>Match the scan, orthorectified by the current orientation, with the reference orthophoto</source>
        <translation>A jelenlegi tájékozással ortorektifikált kép illesztése a referencia-ortofotóhoz</translation>
    </message>
    <message>
        <source>NCC</source>
        <translation>NCC</translation>
    </message>
    <message>
        <source>Open a scan first.</source>
        <translation>Először nyisson meg egy szkennelt képet.</translation>
    </message>
    <message>
        <source>Proposed GCPs</source>
        <translation>Javasolt illesztőpontok</translation>
    </message>
    <message>
        <source>Reference orthophoto</source>
        <translation>Referencia-ortofotó</translation>
    </message>
    <message>
        <source>Reject</source>
        <translation>Elvetés</translation>
    </message>
    <message>
        <source>Reject all</source>
        <translation>Összes elvetése</translation>
    </message>
    <message>
        <source>Reject proposed GCPs</source>
        <translation>Javasolt illesztőpontok elvetése</translation>
    </message>
    <message>
        <source>The reference orthophoto and the DEM are the same layer: choose the orthophoto.</source>
        <translation>A referencia-ortofotó és a domborzatmodell ugyanaz a réteg: válassza ki az ortofotót.</translation>
    </message>
    <message>
        <source>X (m)</source>
        <translation>X (m)</translation>
    </message>
    <message>
        <source>Y (m)</source>
        <translation>Y (m)</translation>
    </message>
    <message>
        <source>Z (m)</source>
        <translation>Z (m)</translation>
    </message>
    <message>
        <source>col (px)</source>
        <translation>oszlop (px)</translation>
    </message>
    <message>
        <source>row (px)</source>
        <translation>sor (px)</translation>
    </message>
    <message>
        <source>|v| (px)</source>
        <translation>|v| (px)</translation>
    </message>
    <message>
        <source>GCP CRS</source>
        <translation>Pontok koordináta-rendszere</translation>
    </message>
    <message>
        <source>The coordinate reference system of the GCPs' X, Y (the project's object CRS)</source>
        <translation>Az illesztőpontok X, Y koordinátáinak vonatkozási rendszere (a projekt tárgykoordináta-rendszere)</translation>
    </message>
</context>
<context>
    <name>RpcOrtho</name>
    <message>
        <source>Fiducials dock</source>
        <translation>Keretjelek panel</translation>
    </message>
    <message>
        <source>Generate RPC VRT…</source>
        <translation>RPC VRT készítése…</translation>
    </message>
    <message>
        <source>Ground control dock</source>
        <translation>Illesztőpontok panel</translation>
    </message>
    <message>
        <source>Orthorectify…</source>
        <translation>Ortorektifikálás…</translation>
    </message>
    <message>
        <source>Project file: {file}</source>
        <translation>Projektfájl: {file}</translation>
    </message>
    <message>
        <source>RPC Ortho</source>
        <translation>RPC Ortho</translation>
    </message>
    <message>
        <source>The position col {col:.1f}, row {row:.1f} px is outside the scan (0…{w} × 0…{h} px): nothing was placed.</source>
        <translation>Az oszlop {col:.1f}, sor {row:.1f} px pozíció a szkennelt képen kívül esik (0…{w} × 0…{h} px): semmi sem került elhelyezésre.</translation>
    </message>
    <message>
        <source>σ0 not estimable without redundancy (add {needed})</source>
        <translation>σ0 nem becsülhető (adjon hozzá {needed})</translation>
    </message>
    <message>
        <source>σ0 {s0:.1f} µm</source>
        <translation>σ0 {s0:.1f} µm</translation>
    </message>
</context>
<context>
    <name>RpcOrthoCommands</name>
    <message>
        <source>Add GCP</source>
        <translation>Illesztőpont hozzáadása</translation>
    </message>
    <message>
        <source>Delete GCP</source>
        <translation>Illesztőpont törlése</translation>
    </message>
    <message>
        <source>Edit GCP</source>
        <translation>Illesztőpont szerkesztése</translation>
    </message>
    <message>
        <source>Place fiducial</source>
        <translation>Keretjel elhelyezése</translation>
    </message>
    <message>
        <source>Remove fiducial</source>
        <translation>Keretjel eltávolítása</translation>
    </message>
</context>
<context>
    <name>RpcOrthoSession</name>
    <message>
        <source>Place at least 3 GCPs with pixel and ground coordinates.</source>
        <translation>Helyezzen el legalább 3 illesztőpontot kép- és terepi koordinátákkal.</translation>
    </message>
    <message>
        <source>Place at least {n} fiducials.</source>
        <translation>Helyezzen el legalább {n} keretjelet.</translation>
    </message>
    <message>
        <source>Place the fiducials first: the resection needs them.</source>
        <translation>Először a keretjeleket helyezze el: a hátrametszéshez szükségesek.</translation>
    </message>
    <message>
        <source>The interior orientation module (core/interior.py) is missing.</source>
        <translation>Hiányzik a belső tájékozás modulja (core/interior.py).</translation>
    </message>
    <message>
        <source>The resection module is missing: {error}</source>
        <translation>Hiányzik a hátrametszés modulja: {error}</translation>
    </message>
</context>
<context>
    <name>RpcOrthoTasks</name>
    <message>
        <source>Building overviews of the scan</source>
        <translation>A szkennelt kép áttekintő piramisainak készítése</translation>
    </message>
    <message>
        <source>Building overviews was cancelled.</source>
        <translation>Az áttekintő piramisok készítése megszakítva.</translation>
    </message>
    <message>
        <source>GDAL cannot open the scan: </source>
        <translation>A GDAL nem tudja megnyitni a képet: </translation>
    </message>
    <message>
        <source>Detecting the fiducial marks</source>
        <translation>Keretjelek felismerése</translation>
    </message>
    <message>
        <source>The detection was cancelled.</source>
        <translation>A felismerés megszakítva.</translation>
    </message>
</context>
<context>
    <name>ScanWindow</name>
    <message>
        <source>Full scan</source>
        <translation>Teljes kép</translation>
    </message>
    <message>
        <source>Pan (drag the scan)</source>
        <translation>Mozgatás (a kép húzása)</translation>
    </message>
    <message>
        <source>Pop out: the scan in a large window</source>
        <translation>Kiemelés: a kép nagy ablakban</translation>
    </message>
    <message>
        <source>RPC Ortho — scan</source>
        <translation>RPC Ortho — kép</translation>
    </message>
    <message>
        <source>Zoom in</source>
        <translation>Nagyítás</translation>
    </message>
    <message>
        <source>Zoom out</source>
        <translation>Kicsinyítés</translation>
    </message>
    <message>
        <source>Zoom to the selected point</source>
        <translation>Nagyítás a kijelölt pontra</translation>
    </message>
</context>
<context>
    <name>BatchRpc</name>
    <message>
        <source>DEM for the terrain heights</source>
        <translation>DTM a terepmagasságokhoz</translation>
    </message>
    <message>
        <source>Give both the lowest and the highest terrain height, or neither (to take them from the DEM).</source>
        <translation>Adja meg a legkisebb és a legnagyobb terepmagasságot is, vagy egyiket sem (ekkor a DTM-ből veszi).</translation>
    </message>
    <message>
        <source>The RPCs are fitted over the terrain's height range (in the heights' datum); leave both empty to take each photo's from the DEM.</source>
        <translation>Az RPC-ket a terep magassági tartományára illeszti (a magasságok dátumában); hagyja mindkettőt üresen, hogy minden felvételét a DTM-ből vegye.</translation>
    </message>
    <message>
        <source>Without a height range: each photo's lowest and highest terrain height from this DEM over its footprint (+10 %). Its heights must be in the heights' datum.</source>
        <translation>Magassági tartomány nélkül: minden felvétel legkisebb és legnagyobb terepmagassága ebből a DTM-ből a lefedett terület fölött (+10 %). Magasságainak a magasságok dátumában kell lenniük.</translation>
    </message>
    <message>
        <source>Ground frame</source>
        <translation>Terepi vonatkoztatási rendszer</translation>
    </message>
    <message>
        <source>Projected flat frame (published method)</source>
        <translation>Vetületi sík rendszer (publikált módszer)</translation>
    </message>
    <message>
        <source>Rigorous local ENU (recommended)</source>
        <translation>Szigorú helyi ENU (ajánlott)</translation>
    </message>
    <message>
        <source>Rigorous: each photo in a local east-north-up frame at its nadir (Earth curvature and the map projection's scale accounted for; the angles carried from the grid into it). Projected: the table's grid taken as a flat frame.</source>
        <translation>Szigorú: minden felvétel a nadírpontjánál felvett helyi kelet-észak-fel rendszerben (a Föld görbületét és a vetület méretarányát figyelembe veszi; a szögeket a vetületi rácsból átviszi bele). Vetületi: a táblázat vetületi rácsát sík rendszernek tekinti.</translation>
    </message>
    <message>
        <source>The one camera of all photos: focal_mm, principal_point_mm (from the image centre for a digital camera, ξ right, η up) or principal_point_px, pixel_size_um or sensor_size_mm, the distortion (table or Brown lens); fiducials_mm for film scans.</source>
        <translation>Az összes felvétel egyetlen kamerája: focal_mm, principal_point_mm (digitális kameránál a kép közepétől, ξ jobbra, η felfelé) vagy principal_point_px, pixel_size_um vagy sensor_size_mm, az elrajzolás (táblázat vagy Brown-objektív); filmszkeneknél fiducials_mm.</translation>
    </message>
    <message>
        <source>The sensor's pixel pitch, if the camera file does not give it; leave empty for film scans (every row gives a fiducial CSV).</source>
        <translation>Az érzékelő pixelmérete, ha a kamerafájl nem adja meg; filmszkeneknél hagyja üresen (minden sor keretjel-CSV-t ad).</translation>
    </message>
    <message>
        <source>phi, omega, kappa (R = Rφ·Rω·Rκ)</source>
        <translation>phi, omega, kappa (R = Rφ·Rω·Rκ)</translation>
    </message>
    <message>
        <source>Angle convention</source>
        <translation>Szögkonvenció</translation>
    </message>
    <message>
        <source>As given, the DEM's datum (consistent)</source>
        <translation>A DEM dátumában (konzisztens)</translation>
    </message>
    <message>
        <source>Atmospheric refraction</source>
        <translation>Légköri refrakció</translation>
    </message>
    <message>
        <source>Batch RPC VRTs from known orientations</source>
        <translation>RPC VRT-k kötegben, ismert tájékozásokból</translation>
    </message>
    <message>
        <source>CRS of the table (projected)</source>
        <translation>A táblázat koordináta-rendszere (vetületi)</translation>
    </message>
    <message>
        <source>Camera calibration JSON</source>
        <translation>Kamerakalibráció (JSON)</translation>
    </message>
    <message>
        <source>Cancelled: the VRTs written so far are complete; the summary report lists the rows not run: </source>
        <translation>Megszakítva: az eddig megírt VRT-k teljesek; az összesítő jelentés felsorolja a fel nem dolgozott sorokat: </translation>
    </message>
    <message>
        <source>Cannot write the summary report: </source>
        <translation>Az összesítő jelentés nem írható: </translation>
    </message>
    <message>
        <source>Consistent: z and the terrain heights are in the DEM's vertical datum (e.g. orthometric), which the RPC heights carry. Ellipsoidal: they are ellipsoidal heights; Orthorectify then gives GDAL ellipsoidal DEM heights.</source>
        <translation>Konzisztens: a z és a terepmagasságok a DEM magassági dátumában vannak (pl. normálmagasság), ezt hordozzák az RPC-magasságok. Ellipszoidi: ellipszoidi magasságok; az Ortorektifikálás ekkor ellipszoidi DEM-magasságokat ad a GDAL-nak.</translation>
    </message>
    <message>
        <source>Default: &lt;table name&gt;_batch_report.html beside the table. A report of an earlier run is kept as .bak; a file of this name that RPC Ortho did not write is never replaced.</source>
        <translation>Alapértelmezés: &lt;táblázat neve&gt;_batch_report.html a táblázat mellett. Egy korábbi futás jelentése .bak néven megmarad; az ilyen nevű fájlt, amelyet nem az RPC Ortho írt, soha nem írja felül.</translation>
    </message>
    <message>
        <source>Default: &lt;table name&gt;_batch_report.json beside the table. A report of an earlier run is kept as .bak; a file of this name that RPC Ortho did not write is never replaced.</source>
        <translation>Alapértelmezés: &lt;táblázat neve&gt;_batch_report.json a táblázat mellett. Egy korábbi futás jelentése .bak néven megmarad; az ilyen nevű fájlt, amelyet nem az RPC Ortho írt, soha nem írja felül.</translation>
    </message>
    <message>
        <source>Ellipsoidal</source>
        <translation>Ellipszoidi</translation>
    </message>
    <message>
        <source>Folder of the VRTs</source>
        <translation>A VRT-k mappája</translation>
    </message>
    <message>
        <source>Frame photos</source>
        <translation>Keretkamerás felvételek</translation>
    </message>
    <message>
        <source>Give the CRS of the photo table.</source>
        <translation>Adja meg a felvételtáblázat koordináta-rendszerét.</translation>
    </message>
    <message>
        <source>Heights' datum</source>
        <translation>A magasságok dátuma</translation>
    </message>
    <message>
        <source>Highest terrain height (m)</source>
        <translation>Max. terepmagasság (m)</translation>
    </message>
    <message>
        <source>Include lens distortion</source>
        <translation>Lencseelrajzolás figyelembevétele</translation>
    </message>
    <message>
        <source>Lowest terrain height (m)</source>
        <translation>Min. terepmagasság (m)</translation>
    </message>
    <message>
        <source>Model the camera's calibrated radial distortion.</source>
        <translation>A kamera kalibrált radiális elrajzolásának modellezése.</translation>
    </message>
    <message>
        <source>No photo succeeded; the summary report lists why: </source>
        <translation>Egyetlen felvétel sem sikerült; az összesítő jelentés megadja az okokat: </translation>
    </message>
    <message>
        <source>One row per photo. Columns: photo (the image file, relative to the CSV's folder or absolute), x, y, z (projection centre, metres), omega, phi, kappa or yaw, pitch, roll (degrees); optional: convention (opk or ypr, for this row), fiducials (a fiducial CSV id,col,row of a film scan).</source>
        <translation>Felvételenként egy sor. Oszlopok: photo (a képfájl, a CSV mappájához képest vagy abszolút úttal), x, y, z (vetítési középpont, méter), omega, phi, kappa vagy yaw, pitch, roll (fok); választható: convention (opk vagy ypr, az adott sorra), fiducials (egy filmszken id,col,row keretjel-CSV-je).</translation>
    </message>
    <message>
        <source>Overwrite existing VRTs</source>
        <translation>Meglévő VRT-k felülírása</translation>
    </message>
    <message>
        <source>Photo table (CSV)</source>
        <translation>Felvételtáblázat (CSV)</translation>
    </message>
    <message>
        <source>Photo table: </source>
        <translation>Felvételtáblázat: </translation>
    </message>
    <message>
        <source>Photos failed</source>
        <translation>Sikertelen felvételek</translation>
    </message>
    <message>
        <source>Photos written</source>
        <translation>Elkészült felvételek</translation>
    </message>
    <message>
        <source>Digital camera pixel size (µm)</source>
        <translation>Digitális pixelméret (µm)</translation>
    </message>
    <message>
        <source>Polynomial order of the RPC (3 = full RPC00B).</source>
        <translation>Az RPC polinom fokszáma (3 = teljes RPC00B).</translation>
    </message>
    <message>
        <source>RPC order</source>
        <translation>RPC fokszám</translation>
    </message>
    <message>
        <source>Replace a VRT of the same name; if off, an existing VRT fails its row. Inputs are never replaced.</source>
        <translation>Azonos nevű VRT felülírása; kikapcsolva egy meglévő VRT az adott sor hibáját okozza. Bemenetet sosem ír felül.</translation>
    </message>
    <message>
        <source>Summary report (HTML)</source>
        <translation>Összesítő jelentés (HTML)</translation>
    </message>
    <message>
        <source>Summary report (JSON)</source>
        <translation>Összesítő jelentés (JSON)</translation>
    </message>
    <message>
        <source>The projected CRS of x, y; omega, phi, kappa are angles in this grid's frame.</source>
        <translation>Az x, y vetületi koordináta-rendszere; az omega, phi, kappa szögek ennek a rácsnak a rendszerében értendők.</translation>
    </message>
    <message>
        <source>The standard atmosphere's refraction (Bertram) at each photo's flying height.</source>
        <translation>A normállégkör refrakciója (Bertram) az egyes felvételek repülési magasságán.</translation>
    </message>
    <message>
        <source>VRTs written</source>
        <translation>Megírt VRT-k</translation>
    </message>
    <message>
        <source>Where the VRTs (&lt;photo name&gt;.vrt) go; empty: beside each photo.</source>
        <translation>A VRT-k (&lt;felvétel neve&gt;.vrt) helye; üresen: az egyes felvételek mellé.</translation>
    </message>
    <message>
        <source>Writes an RPC VRT for every photo of a CSV table of known exterior orientations (one row per photo: photo, x, y, z and omega, phi, kappa or yaw, pitch, roll in degrees), all taken with one camera, and one summary report (HTML and JSON) with the status of every row. A row that cannot be done (a missing or non-numeric field, an unknown angle convention, a missing photo, an output that would replace an input) is listed as failed with its reason; the other photos go on. Each RPC is checked through GDAL's RPC transformer against the rigorous camera model.</source>
        <translation>Egy ismert külső tájékozási elemeket tartalmazó CSV-táblázat minden felvételéhez RPC VRT-t ír (felvételenként egy sor: felvétel, x, y, z és omega, phi, kappa vagy irányszög, bólintás, orsózás fokban; mind egy kamerával készült), valamint egy összesítő jelentést (HTML és JSON) minden sor állapotával. A nem feldolgozható sor (hiányzó vagy nem számszerű mező, ismeretlen szögkonvenció, hiányzó felvétel, bemenetet felülíró kimenet) hibásként, okával együtt szerepel; a többi felvétel feldolgozása folytatódik. Minden RPC-t a GDAL RPC-transzformátorával ellenőriz a szigorú kameramodellhez képest.</translation>
    </message>
    <message>
        <source>failed; report: </source>
        <translation>sikertelen; jelentés: </translation>
    </message>
    <message>
        <source>ω, φ, κ (Rω·Rφ·Rκ, camera to ground)</source>
        <translation>ω, φ, κ (Rω·Rφ·Rκ, kamerából terepre)</translation>
    </message>
    <message>
        <source>omega, phi, kappa: the photogrammetric angles in the projected grid. yaw, pitch, roll: aerospace angles of the aircraft (yaw clockwise from true north, pitch nose up, roll right wing down), camera looking down with its image top forward; the meridian convergence is applied. A row's convention column overrides this.</source>
        <translation>omega, phi, kappa: fotogrammetriai szögek a vetületi rácsban. yaw, pitch, roll: a repülőgép légiközlekedési szögei (irányszög a földrajzi északtól az óramutató járásával, bólintás orral fel, orsózás jobb szárnnyal le), a kamera lefelé néz, képének teteje előre; a meridiánkonvergenciát figyelembe veszi. Egy sor convention oszlopa felülírja.</translation>
    </message>
    <message>
        <source>refused by the reader</source>
        <translation>az olvasó elutasította</translation>
    </message>
    <message>
        <source>rows, </source>
        <translation>sor, </translation>
    </message>
    <message>
        <source>succeeded, </source>
        <translation>sikeres, </translation>
    </message>
    <message>
        <source>yaw, pitch, roll (GNSS/IMU)</source>
        <translation>yaw, pitch, roll (GNSS/IMU)</translation>
    </message>
</context>
<context>
    <name>MosaicOrthophotos</name>
    <message>
        <source>(CRS units) per pixel, </source>
        <translation>(koordináta-rendszer egység) pixelenként, </translation>
    </message>
    <message>
        <source>Joins orthophotos into one VRT mosaic (what gdalbuildvrt makes), e.g. the results of Orthorectify in batch mode. All orthophotos must share the CRS and the bands; the mosaic takes the finest pixel size; where they overlap the later one in the list is on top, except where it has no data (nodata or alpha). Nothing is copied: the VRT refers to the orthophotos.</source>
        <translation>Ortofotókat egyesít egy VRT-mozaikba (amit a gdalbuildvrt készít), pl. a kötegben futtatott Ortorektifikálás eredményeit. Minden ortofotónak azonos koordináta-rendszerben és sávokkal kell lennie; a mozaik a legfinomabb pixelméretet veszi; átfedésben a listában későbbi van felül, kivéve ahol nincs adata (nodata vagy alfa). Semmit sem másol: a VRT az ortofotókra hivatkozik.</translation>
    </message>
    <message>
        <source>Mosaic VRT</source>
        <translation>Mozaik VRT</translation>
    </message>
    <message>
        <source>Mosaic orthophotos (VRT)</source>
        <translation>Ortofotók mozaikolása (VRT)</translation>
    </message>
    <message>
        <source>Orthophotos</source>
        <translation>Ortofotók</translation>
    </message>
    <message>
        <source>Orthophotos in the mosaic</source>
        <translation>Ortofotók a mozaikban</translation>
    </message>
    <message>
        <source>Orthorectification</source>
        <translation>Ortorektifikálás</translation>
    </message>
    <message>
        <source>Overwrite an existing mosaic</source>
        <translation>Meglévő mozaik felülírása</translation>
    </message>
    <message>
        <source>Replace an existing file of that name; an orthophoto is never replaced.</source>
        <translation>Az azonos nevű meglévő fájl cseréje; ortofotót soha nem ír felül.</translation>
    </message>
    <message>
        <source>The VRT written (its paths to the orthophotos relative to it where possible).</source>
        <translation>A megírt VRT (az ortofotók útvonalai lehetőleg hozzá képest relatívak).</translation>
    </message>
    <message>
        <source>The mosaic is a VRT: give a file name ending in .vrt, not </source>
        <translation>A mozaik VRT: .vrt végű fájlnevet adjon meg, nem ezt: </translation>
    </message>
    <message>
        <source>The orthophotos, in drawing order (the last one on top).</source>
        <translation>Az ortofotók rajzolási sorrendben (az utolsó felül).</translation>
    </message>
    <message>
        <source>orthophotos → </source>
        <translation>ortofotó → </translation>
    </message>
</context>
<context>
    <name>RefineRpc</name>
    <message>
        <source> has no number in its column, row or height field.</source>
        <translation> oszlop-, sor- vagy magasságmezőjében nincs szám.</translation>
    </message>
    <message>
        <source>: choose its pixel column and row fields.</source>
        <translation>: válassza ki a pixeloszlop és -sor mezőket.</translation>
    </message>
    <message>
        <source>A raster with RPCs GDAL reads: VRT, GeoTIFF with the RPC tag, an .RPB or _RPC.TXT beside it.</source>
        <translation>A GDAL által olvasott RPC-s raszter: VRT, RPC-címkés GeoTIFF, mellette .RPB vagy _RPC.TXT.</translation>
    </message>
    <message>
        <source>Blunder threshold (standardized residual)</source>
        <translation>Durvahiba-küszöb (standardizált maradék)</translation>
    </message>
    <message>
        <source>CRS of the GCP coordinates when the file does not name one (a CSV crs column wins).</source>
        <translation>Az illesztőpont-koordináták rendszere, ha a fájl nem ad meg egyet (a CSV crs oszlopa elsőbbséget élvez).</translation>
    </message>
    <message>
        <source>CSV id,col,row,x,y[,z,check,crs] (GDAL pixels) or a QGIS Georeferencer .points file.</source>
        <translation>CSV id,col,row,x,y[,z,check,crs] (GDAL-pixelek) vagy QGIS Georeferencer .points fájl.</translation>
    </message>
    <message>
        <source>Check-point ids that are not among the GCPs (check the spelling): </source>
        <translation>Ellenőrzőpont-azonosítók, amelyek nincsenek a GCP-k között (ellenőrizze az írásmódot): </translation>
    </message>
    <message>
        <source>Cannot write the report: </source>
        <translation>A jelentés nem írható: </translation>
    </message>
    <message>
        <source>Check-point field</source>
        <translation>Ellenőrző pont mező</translation>
    </message>
    <message>
        <source>Check-point ids</source>
        <translation>Ellenőrző pontok azonosítói</translation>
    </message>
    <message>
        <source>Comma-separated ids of GCPs kept out of the fit and used as check points.</source>
        <translation>Az illesztésből kihagyott, ellenőrző pontként használt illesztőpontok vesszővel elválasztott azonosítói.</translation>
    </message>
    <message>
        <source>Correction model</source>
        <translation>Javítási modell</translation>
    </message>
    <message>
        <source>DEM for missing heights</source>
        <translation>DEM hiányzó magasságokhoz</translation>
    </message>
    <message>
        <source>A .vrt file (another extension is refused before the run). Default: &lt;name&gt;_refined.vrt beside the image.</source>
        <translation>Egy .vrt fájl (más kiterjesztést a futás előtt elutasít). Alapértelmezés: &lt;név&gt;_refined.vrt a kép mellett.</translation>
    </message>
    <message>
        <source>The refined RPC raster is a VRT (a small XML file referring to the image): name the output {vrt} instead of {output}.</source>
        <translation>A finomított RPC-raszter VRT (a képre hivatkozó kis XML-fájl): a kimenetet {vrt} néven adja meg {output} helyett.</translation>
    </message>
    <message>
        <source>Default: beside the refined VRT.</source>
        <translation>Alapértelmezés: a finomított VRT mellett.</translation>
    </message>
    <message>
        <source>Field with the GCP's height (m).</source>
        <translation>Az illesztőpont magasságát (m) tartalmazó mező.</translation>
    </message>
    <message>
        <source>Field with the GCP's id (default: its number).</source>
        <translation>Az illesztőpont azonosítóját tartalmazó mező (alapértelmezés: a sorszáma).</translation>
    </message>
    <message>
        <source>Field with the GCP's image column (px).</source>
        <translation>Az illesztőpont képoszlopát (px) tartalmazó mező.</translation>
    </message>
    <message>
        <source>Field with the GCP's image row (px).</source>
        <translation>Az illesztőpont képsorát (px) tartalmazó mező.</translation>
    </message>
    <message>
        <source>Fitting the correction and refitting the RPC…</source>
        <translation>A javítás illesztése és az RPC újraillesztése…</translation>
    </message>
    <message>
        <source>For orthometric heights: a PROJ geoid grid (egm96_15.gtx) or a vertical CRS (EPSG:3855).</source>
        <translation>Normálmagasságokhoz: PROJ geoidrács (egm96_15.gtx) vagy magassági rendszer (EPSG:3855).</translation>
    </message>
    <message>
        <source>GCP CRS</source>
        <translation>Pontok koordináta-rendszere</translation>
    </message>
    <message>
        <source>GCP feature </source>
        <translation>Illesztőpont-objektum: </translation>
    </message>
    <message>
        <source>GCP file (.csv or .points)</source>
        <translation>Pontfájl (.csv vagy .points)</translation>
    </message>
    <message>
        <source>GCP heights are</source>
        <translation>Az illesztőpontok magassága</translation>
    </message>
    <message>
        <source>GCP point layer</source>
        <translation>Illesztőpontréteg (pont)</translation>
    </message>
    <message>
        <source>GCPs whose standardized residual exceeds it are flagged.</source>
        <translation>Az ennél nagyobb standardizált maradékú illesztőpontokat megjelöli.</translation>
    </message>
    <message>
        <source>GCPs without a height take it from this DEM (bilinear); its heights are of the kind below.</source>
        <translation>A magasság nélküli illesztőpontok ebből a DEM-ből kapják (bilineárisan); magasságai az alább megadott fajtájúak.</translation>
    </message>
    <message>
        <source>Geoid (grid or vertical CRS)</source>
        <translation>Geoid (rács vagy EPSG-kód)</translation>
    </message>
    <message>
        <source>Give the GCPs either as a file or as a layer, not both.</source>
        <translation>Az illesztőpontokat fájlként vagy rétegként adja meg, ne mindkettőként.</translation>
    </message>
    <message>
        <source>HTML report</source>
        <translation>HTML jelentés</translation>
    </message>
    <message>
        <source>Height field</source>
        <translation>Magasság mező</translation>
    </message>
    <message>
        <source>Heights from the DEM for </source>
        <translation>Magasságok a DEM-ből: </translation>
    </message>
    <message>
        <source>Id field</source>
        <translation>Azonosító mező</translation>
    </message>
    <message>
        <source>JSON report</source>
        <translation>JSON jelentés</translation>
    </message>
    <message>
        <source>Leave-one-out RMS (m)</source>
        <translation>Egy-kihagyásos RMS (m)</translation>
    </message>
    <message>
        <source>Leave-one-out RMS (px)</source>
        <translation>Egy-kihagyásos RMS (px)</translation>
    </message>
    <message>
        <source>Measures and removes the bias of an existing RPC (vendor RPCs of QuickBird, WorldView, Pleiades, SPOT, or any RPC raster) with GCPs: an image-space correction (shift, shift and drift along the rows, or affine) fitted by least squares, with σ0, parameter standard deviations, residuals before and after in pixels and metres, blunder flags, check points and leave-one-out residuals. The refined RPC is written as a plain RPC00B in a VRT beside the image (checked through GDAL's RPC transformer), which Orthorectify reads as it is.</source>
        <translation>Egy meglévő RPC (QuickBird, WorldView, Pléiades, SPOT szállítói RPC-i vagy bármely RPC-s raszter) torzítását méri és távolítja el illesztőpontokkal: képtérbeli javítás (eltolás, eltolás és sorok menti sodródás, vagy affin) legkisebb négyzetes illesztéssel, σ0-lal, a paraméterek szórásával, a javítás előtti és utáni maradék ellentmondásokkal pixelben és méterben, durvahiba-jelöléssel, ellenőrző pontokkal és egy-kihagyásos (leave-one-out) maradékokkal. A finomított RPC-t egyszerű RPC00B-ként írja egy VRT-be a kép mellé (a GDAL RPC-transzformátorával ellenőrizve), amelyet az Ortorektifikálás úgy olvas, ahogy van.</translation>
    </message>
    <message>
        <source>No GCPs: give a GCP file (.csv or .points) or a GCP point layer.</source>
        <translation>Nincsenek illesztőpontok: adjon meg illesztőpontfájlt (.csv vagy .points) vagy pontréteget.</translation>
    </message>
    <message>
        <source>Orientation project the VRT belongs to</source>
        <translation>A VRT-hez tartozó tájékozási projekt</translation>
    </message>
    <message>
        <source>Overwrite an existing refined VRT</source>
        <translation>Meglévő finomított VRT felülírása</translation>
    </message>
    <message>
        <source>Pixel column field</source>
        <translation>Pixeloszlop mező</translation>
    </message>
    <message>
        <source>Pixel row field</source>
        <translation>Pixelsor mező</translation>
    </message>
    <message>
        <source>Points at the GCPs' ground positions, with their pixel column and row in fields.</source>
        <translation>Pontok az illesztőpontok terepi helyén, pixeloszlopukkal és -sorukkal mezőkben.</translation>
    </message>
    <message>
        <source>RMS at GCPs after (px)</source>
        <translation>RMS az illesztőpontokon utána (px)</translation>
    </message>
    <message>
        <source>RMS at GCPs before (px)</source>
        <translation>RMS az illesztőpontokon előtte (px)</translation>
    </message>
    <message>
        <source>RMS at check points (px)</source>
        <translation>RMS az ellenőrző pontokon (px)</translation>
    </message>
    <message>
        <source>RPC heights are ellipsoidal: orthometric heights are converted with the geoid below.</source>
        <translation>Az RPC-magasságok ellipszoidiak: a normálmagasságokat az alábbi geoiddal alakítja át.</translation>
    </message>
    <message>
        <source>RPC raster</source>
        <translation>RPC-s raszter</translation>
    </message>
    <message>
        <source>Recorded in the refined VRT, so that the Ground control dock may replace its own output.</source>
        <translation>A finomított VRT-ben rögzítve, hogy az Illesztőpontok panel a saját kimenetét lecserélhesse.</translation>
    </message>
    <message>
        <source>Refine RPC with GCPs</source>
        <translation>RPC finomítása illesztőpontokkal</translation>
    </message>
    <message>
        <source>Refined RPC raster (VRT)</source>
        <translation>Finomított RPC-raszter (VRT)</translation>
    </message>
    <message>
        <source>Replace &lt;name&gt;_refined.vrt if it exists (never the input).</source>
        <translation>A &lt;név&gt;_refined.vrt felülírása, ha létezik (a bemenetet soha).</translation>
    </message>
    <message>
        <source>Satellite images</source>
        <translation>Műholdképek</translation>
    </message>
    <message>
        <source>Shift: 2 parameters; shift and drift: a shift drifting along the rows (time); affine: 6.</source>
        <translation>Eltolás: 2 paraméter; eltolás és sodródás: a sorok (idő) mentén változó eltolás; affin: 6.</translation>
    </message>
    <message>
        <source>Suspected blunders</source>
        <translation>Gyanús durva hibák</translation>
    </message>
    <message>
        <source>The GCP layer has no field </source>
        <translation>Az illesztőpontrétegnek nincs ilyen mezője: </translation>
    </message>
    <message>
        <source>The GCPs' CRS is not known: give the GCP CRS.</source>
        <translation>Az illesztőpontok koordináta-rendszere ismeretlen: adja meg.</translation>
    </message>
    <message>
        <source>The RPC raster cannot be opened.</source>
        <translation>Az RPC-raszter nem nyitható meg.</translation>
    </message>
    <message>
        <source>True for check points (not fitted).</source>
        <translation>Igaz az ellenőrző pontokra (nem illeszti őket).</translation>
    </message>
    <message>
        <source>affine (≥ 3 GCPs)</source>
        <translation>affin (≥ 3 illesztőpont)</translation>
    </message>
    <message>
        <source>ellipsoidal</source>
        <translation>ellipszoidi</translation>
    </message>
    <message>
        <source>orthometric (above the geoid)</source>
        <translation>normálmagasság (a geoid felett)</translation>
    </message>
    <message>
        <source>shift (≥ 1 GCP)</source>
        <translation>eltolás (≥ 1 illesztőpont)</translation>
    </message>
    <message>
        <source>shift and drift (≥ 2 GCPs)</source>
        <translation>eltolás és sodródás (≥ 2 illesztőpont)</translation>
    </message>
    <message>
        <source>{model}: σ0 {s0} px; GCP RMS {before} → {after} px; check RMS {check} px; leave-one-out {loo} px ({loo_m} m); the refined RPC through GDAL is {gdal} px from the refined model</source>
        <translation>{model}: σ0 {s0} px; illesztőpont-RMS {before} → {after} px; ellenőrző RMS {check} px; egy-kihagyásos {loo} px ({loo_m} m); a finomított RPC a GDAL-on át {gdal} px-re van a finomított modelltől</translation>
    </message>
    <message>
        <source>σ0 (px)</source>
        <translation>σ0 (px)</translation>
    </message>
</context>
<context>
    <name>DetectFiducials</name>
    <message>
        <source>Detect fiducials (batch interior orientation)</source>
        <translation>Keretjelek keresése (kötegelt belső tájékozás)</translation>
    </message>
    <message>
        <source>Frame photos</source>
        <translation>Keretkamerás felvételek</translation>
    </message>
    <message>
        <source>Finds the fiducial marks of every scan in a folder, all taken with one camera, fits each scan's interior orientation and writes its project file (&lt;scan&gt;.rpcortho.json) with the marks and their residuals. Marks that cannot be trusted (scratched, dark, cut off, inconsistent with the others) are flagged and left out, never guessed. A project whose marks were placed by hand is left unchanged unless 'Replace manual marks' is set. The summary table lists every scan: marks found, flagged marks and why, RMS, orientation, seconds.</source>
        <translation>Megkeresi egy mappa minden, egyazon kamerával készült szkennelt képén a keretjeleket, illeszti a képek belső tájékozását, és megírja a projektfájljukat (&lt;kép&gt;.rpcortho.json) a jelekkel és maradék ellentmondásaikkal. A megbízhatatlan jeleket (karcos, sötét, levágott, a többivel ellentmondó) megjelöli és kihagyja, sosem találgat. A kézzel elhelyezett jeleket tartalmazó projektet változatlanul hagyja, hacsak a „Kézi jelek cseréje” nincs bekapcsolva. Az összesítő táblázat minden képet felsorol: talált jelek, megjelölt jelek és okuk, RMS, elforgatás, másodperc.</translation>
    </message>
    <message>
        <source>The folder holding the raw scans of one camera.</source>
        <translation>Az egy kamera szkennelt nyers képeit tartalmazó mappa.</translation>
    </message>
    <message>
        <source>The camera: fiducials_mm (the calibrated layout) and fiducial_mark (kind: cross, dot, circle_dot or ring_cross; size_mm, line_mm, dot_mm; polarity bright or dark), as the Fiducials dock saves it.</source>
        <translation>A kamera: fiducials_mm (a kalibrált elrendezés) és fiducial_mark (fajta: cross, dot, circle_dot vagy ring_cross; size_mm, line_mm, dot_mm; polaritás bright vagy dark), ahogy a Keretjelek panel menti.</translation>
    </message>
    <message>
        <source>Which files of the folder are scans, separated by ';' (case-insensitive).</source>
        <translation>A mappa mely fájljai szkennelt képek, ';'-vel elválasztva (kis- és nagybetű egyenértékű).</translation>
    </message>
    <message>
        <source>The scanner's pixel size; empty: estimated from the scan's size (240 mm of film).</source>
        <translation>A szkenner pixelmérete; üresen: a kép méretéből becsülve (240 mm film).</translation>
    </message>
    <message>
        <source>Also replace marks placed by hand in existing projects (the previous file is kept as .bak).</source>
        <translation>A meglévő projektek kézzel elhelyezett jeleinek cseréje is (az előző fájl .bak néven megmarad).</translation>
    </message>
    <message>
        <source>One row per scan. Default: fiducials_summary.csv in the folder of scans.</source>
        <translation>Képenként egy sor. Alapértelmezés: fiducials_summary.csv a képek mappájában.</translation>
    </message>
    <message>
        <source>Folder of scans</source>
        <translation>Szkennelt képek mappája</translation>
    </message>
    <message>
        <source>Camera calibration JSON</source>
        <translation>Kamerakalibráció (JSON)</translation>
    </message>
    <message>
        <source>File name patterns</source>
        <translation>Fájlnévminták</translation>
    </message>
    <message>
        <source>Scan pixel size (µm)</source>
        <translation>Szkennelési pixelméret (µm)</translation>
    </message>
    <message>
        <source>Replace manual marks</source>
        <translation>Kézi jelek cseréje</translation>
    </message>
    <message>
        <source>Summary table</source>
        <translation>Összesítő táblázat</translation>
    </message>
    <message>
        <source>Scans</source>
        <translation>Képek</translation>
    </message>
    <message>
        <source>Projects written</source>
        <translation>Megírt projektek</translation>
    </message>
    <message>
        <source>Flagged marks</source>
        <translation>Megjelölt jelek</translation>
    </message>
    <message>
        <source>Seconds per scan</source>
        <translation>Másodperc képenként</translation>
    </message>
    <message>
        <source>The camera file names no fiducial_mark: choose the mark kind in the Fiducials dock and save the camera, or add fiducial_mark to the file.</source>
        <translation>A kamerafájl nem ad meg fiducial_mark-ot: válassza ki a jel fajtáját a Keretjelek panelen, és mentse a kamerát, vagy vegye fel a fiducial_mark mezőt a fájlba.</translation>
    </message>
    <message>
        <source>The camera file needs at least 3 calibrated fiducials (fiducials_mm).</source>
        <translation>A kamerafájlnak legalább 3 kalibrált keretjel kell (fiducials_mm).</translation>
    </message>
    <message>
        <source>No scan in the folder matches the file name patterns.</source>
        <translation>A mappában egyetlen kép sem felel meg a fájlnévmintáknak.</translation>
    </message>
    <message>
        <source>Seconds per scan: {s:.2f}</source>
        <translation>Másodperc képenként: {s:.2f}</translation>
    </message>
    <message>
        <source>The camera file cannot be read: </source>
        <translation>A kamerafájl nem olvasható: </translation>
    </message>
    <message>
        <source>Cannot write the summary table: </source>
        <translation>Az összesítő táblázat nem írható: </translation>
    </message>
</context>
<context>
    <name>GenerateRpcVrt</name>
    <message>
        <source>Generate RPC VRT</source>
        <translation>RPC VRT készítése</translation>
    </message>
    <message>
        <source>Frame photos</source>
        <translation>Keretkamerás felvételek</translation>
    </message>
    <message>
        <source>Solves the orientation of a scanned frame photo (fiducials → interior orientation, GCPs → space resection) and writes Rational Polynomial Coefficients that reproduce the rigorous camera model — by default in a VRT beside the raw scan, ready for Orthorectify or gdalwarp -rpc. Writes an HTML and a JSON accuracy report: interior RMS, exterior orientation with standard deviations, residuals at each GCP through the rigorous model and through the RPC, check points, RPC check-grid fidelity, image scale and GSD.</source>
        <translation>Megoldja egy szkennelt keretkamerás felvétel tájékozását (keretjelek → belső tájékozás, illesztőpontok → térbeli hátrametszés), és a szigorú kameramodellt visszaadó racionális polinom-együtthatókat (RPC) ír — alapértelmezés szerint egy VRT-be a nyers kép mellé, amely az Ortorektifikálás vagy a gdalwarp -rpc számára kész. HTML és JSON pontossági jelentést ír: belső RMS, külső tájékozás szórásokkal, maradék ellentmondások minden illesztőponton a szigorú modellen és az RPC-n át, ellenőrző pontok, az RPC ellenőrzőrács-hűsége, képméretarány és terepi pixelméret.</translation>
    </message>
    <message>
        <source>The orientation project saved by the plugin (camera, fiducials, GCPs, settings). Leave empty to give the raw scan, camera, fiducial and GCP files instead.</source>
        <translation>A bővítmény által mentett tájékozási projekt (kamera, keretjelek, illesztőpontok, beállítások). Hagyja üresen, ha inkább a nyers képet, a kamera-, a keretjel- és az illesztőpontfájlt adja meg.</translation>
    </message>
    <message>
        <source>The scanned photo (no georeference). Only used when no project is given.</source>
        <translation>A szkennelt felvétel (georeferálás nélkül). Csak projekt nélkül használja.</translation>
    </message>
    <message>
        <source>Camera calibration as JSON: focal_mm, principal_point_mm, symmetry_point_mm, fiducials_mm {id: [ξ, η]} and distortion_table {r_mm, delta_r_um}; millimetres and µm.</source>
        <translation>Kamerakalibráció JSON-ként: focal_mm, principal_point_mm, symmetry_point_mm, fiducials_mm {id: [ξ, η]} és distortion_table {r_mm, delta_r_um}; milliméter és µm.</translation>
    </message>
    <message>
        <source>CSV with id,col,row: measured fiducial marks in GDAL pixel coordinates (row down). Not needed for a digital camera (pixel_size_um or sensor_size_mm in the camera JSON).</source>
        <translation>CSV id,col,row oszlopokkal: a mért keretjelek GDAL-pixelkoordinátái (a sor lefelé nő). Digitális kamerához nem kell (pixel_size_um vagy sensor_size_mm a kamera JSON-ban).</translation>
    </message>
    <message>
        <source>QGIS Georeferencer .points file (sourceY = −row) or CSV id,col,row,x,y,z[,check]; points flagged check are reported but not adjusted.</source>
        <translation>QGIS Georeferencer .points fájl (sourceY = −row) vagy CSV id,col,row,x,y,z[,check]; az ellenőrzőnek (check) jelölt pontokat jelenti, de nem illeszti.</translation>
    </message>
    <message>
        <source>Projected CRS of the GCP coordinates when building a project from files (metres).</source>
        <translation>Az illesztőpont-koordináták vetületi rendszere, ha a projekt fájlokból épül (méter).</translation>
    </message>
    <message>
        <source>Terrain-independent: fit to a 3D grid projected through the rigorous camera. Closed form: the published linearization (reproducibility; errors of pixels). GCPs only: fit directly to the GCPs (needs ≥ 7 for order 1).</source>
        <translation>Terepfüggetlen: illesztés a szigorú kamerán át vetített 3D rácsra. Zárt alak: a publikált linearizálás (reprodukálhatóság; pixeles hibák). Csak illesztőpontok: közvetlen illesztés a pontokra (elsőfokúhoz ≥ 7 kell).</translation>
    </message>
    <message>
        <source>Polynomial order of the RPC (3 = full RPC00B, 39 unknowns per coordinate).</source>
        <translation>Az RPC polinom fokszáma (3 = teljes RPC00B, koordinátánként 39 ismeretlen).</translation>
    </message>
    <message>
        <source>Model the calibrated radial distortion in the rigorous model the RPC is fitted to.</source>
        <translation>A kalibrált radiális elrajzolás modellezése abban a szigorú modellben, amelyre az RPC-t illeszti.</translation>
    </message>
    <message>
        <source>Weight of the Tikhonov term on the normalized RPC coefficients (terrain-independent fit). Empty: fit without, and if a denominator comes within 0.2 of zero (a pole) on the check grid, refit with λ = 1e-6 and keep that if its maximum check-grid error is within 25 % (0 does the same). A value &gt; 0 is used as given. The λ used is in the reports.</source>
        <translation>A Tyihonov-tag súlya a normalizált RPC-együtthatókon (terepfüggetlen illesztés). Üresen: illesztés nélküle, és ha egy nevező 0,2-nél közelebb kerül a nullához (pólus) az ellenőrző rácson, újraillesztés λ = 1e-6 értékkel, amit megtart, ha legnagyobb ellenőrzőrács-hibája 25 %-on belül marad (a 0 ugyanezt teszi). A 0-nál nagyobb értéket úgy használja, ahogy megadták. A használt λ a jelentésekben szerepel.</translation>
    </message>
    <message>
        <source>Terrain model (m) whose minimum/maximum over the footprint set the RPC height range. Needed only when the GCPs have no heights (a Georeferencer .points file without a project): their Z is then sampled from it. Without it the height range is the GCP heights ± 50 m.</source>
        <translation>Terepmodell (m), amelynek a lefedett területre vett minimuma/maximuma adja az RPC magassági tartományát. Csak akkor kell, ha az illesztőpontoknak nincs magassága (Georeferencer .points fájl projekt nélkül): a Z-t ekkor belőle veszi. Nélküle a magassági tartomány az illesztőpontok magassága ± 50 m.</translation>
    </message>
    <message>
        <source>Overrides the height range's minimum (m). Default: DEM, else the GCP heights − 50 m.</source>
        <translation>A magassági tartomány minimumát írja felül (m). Alapértelmezés: a DEM, különben az illesztőpontok magassága − 50 m.</translation>
    </message>
    <message>
        <source>Overrides the height range's maximum (m). Default: DEM, else the GCP heights + 50 m.</source>
        <translation>A magassági tartomány maximumát írja felül (m). Alapértelmezés: a DEM, különben az illesztőpontok magassága + 50 m.</translation>
    </message>
    <message>
        <source>How the RPCs are attached to the scan; every format is read by GDAL and gdalwarp -rpc.</source>
        <translation>Hogyan kapcsolódnak az RPC-k a képhez; minden formátumot olvas a GDAL és a gdalwarp -rpc.</translation>
    </message>
    <message>
        <source>Replace an existing VRT/sidecar of the same name; if off, an existing file is an error. An input (the scan and the files GDAL reads for it, a DEM, the project) or a read-only file is never replaced.</source>
        <translation>Azonos nevű VRT/kísérőfájl felülírása; kikapcsolva a meglévő fájl hiba. Bemenetet (a képet és a hozzá olvasott fájlokat, DEM-et, a projektet) vagy írásvédett fájlt sosem ír felül.</translation>
    </message>
    <message>
        <source>The VRT (or GeoTIFF) carrying the RPCs; empty or a temporary output means the scan's base name beside the project file (beside the raw scan without a project). For the VRT format the name ends in .vrt (another extension is refused before the run); for GeoTIFF it becomes .tif (the log says so); the path written is returned. For RPB/_RPC.TXT the sidecar goes beside the raw scan and this output is the scan itself.</source>
        <translation>Az RPC-ket hordozó VRT (vagy GeoTIFF); üres vagy ideiglenes kimenet esetén a kép alapneve a projektfájl mellett (projekt nélkül a nyers kép mellett). VRT formátumnál a név .vrt-re végződik (más kiterjesztést a futás előtt elutasít); GeoTIFF esetén .tif lesz belőle (a napló jelzi); a megírt utat adja vissza. RPB/_RPC.TXT esetén a kísérőfájl a nyers kép mellé kerül, és ez a kimenet maga a kép.</translation>
    </message>
    <message>
        <source>The format is VRT, so the output is a VRT: name it {vrt} instead of {output}, or choose the format "GeoTIFF copy with RPC tags" for a GeoTIFF.</source>
        <translation>A formátum VRT, így a kimenet VRT: nevezze {vrt} néven {output} helyett, vagy GeoTIFF-hez válassza a „GeoTIFF-másolat RPC-címkékkel” formátumot.</translation>
    </message>
    <message>
        <source>The format is GeoTIFF: the output is written as {written}, not {named}.</source>
        <translation>A formátum GeoTIFF: a kimenet {written} néven készül, nem {named} néven.</translation>
    </message>
    <message>
        <source>Accuracy report for people: the table, residual vectors, EO table. Default: beside the output.</source>
        <translation>Pontossági jelentés embereknek: a táblázat, maradékvektorok, külső tájékozási táblázat. Alapértelmezés: a kimenet mellett.</translation>
    </message>
    <message>
        <source>The same numbers for programs (units in the key names). Default: beside the output.</source>
        <translation>Ugyanezek a számok programoknak (mértékegységek a kulcsnevekben). Alapértelmezés: a kimenet mellett.</translation>
    </message>
    <message>
        <source>Give either an orientation project, or the raw scan together with the camera JSON, the fiducial CSV and the GCP file.</source>
        <translation>Adjon meg egy tájékozási projektet, vagy a nyers képet a kamera JSON-nal, a keretjel-CSV-vel és az illesztőpontfájllal együtt.</translation>
    </message>
    <message>
        <source>Project built from files; save it from the dock to keep it.</source>
        <translation>Fájlokból épült projekt; a megtartásához mentse a panelből.</translation>
    </message>
    <message>
        <source>Cancelled: no RPC raster was written (the output path is untouched).</source>
        <translation>Megszakítva: nem készült RPC-raszter (a kimeneti út érintetlen).</translation>
    </message>
    <message>
        <source>No coordinate transformation from the GCP CRS to the DEM's CRS.</source>
        <translation>Nincs koordináta-transzformáció az illesztőpontok rendszeréből a DEM rendszerébe.</translation>
    </message>
    <message>
        <source>: the project belongs to another file, or was saved on a warped view of the scan (its marks may be off too). Open the scan in the Fiducials dock (it takes the size from the file) and check the marks.</source>
        <translation>: a projekt egy másik fájlhoz tartozik, vagy a kép egy torzított nézetén mentették (a jelei is hibásak lehetnek). Nyissa meg a képet a Keretjelek panelen (a méretet a fájlból veszi), és ellenőrizze a jeleket.</translation>
    </message>
    <message>
        <source>Project (.rpcortho.json)</source>
        <translation>Projekt (.rpcortho.json)</translation>
    </message>
    <message>
        <source>Raw scan (without project)</source>
        <translation>Nyers kép (projekt nélkül)</translation>
    </message>
    <message>
        <source>Camera calibration JSON</source>
        <translation>Kamerakalibráció (JSON)</translation>
    </message>
    <message>
        <source>Fiducial measurements (CSV)</source>
        <translation>Keretjel-mérések (CSV)</translation>
    </message>
    <message>
        <source>GCPs (.points or CSV)</source>
        <translation>Illesztőpontok (.points/CSV)</translation>
    </message>
    <message>
        <source>CRS of the GCPs</source>
        <translation>Pontok koordináta-rendszere</translation>
    </message>
    <message>
        <source>RPC method</source>
        <translation>RPC-módszer</translation>
    </message>
    <message>
        <source>RPC order</source>
        <translation>RPC fokszám</translation>
    </message>
    <message>
        <source>Include lens distortion</source>
        <translation>Lencseelrajzolás figyelembevétele</translation>
    </message>
    <message>
        <source>Tikhonov regularization λ (empty = automatic)</source>
        <translation>Tyihonov-regularizáció λ (üres = automatikus)</translation>
    </message>
    <message>
        <source>DEM (GCP heights, height range)</source>
        <translation>DEM (magasság, tartomány)</translation>
    </message>
    <message>
        <source>Lowest terrain height (m)</source>
        <translation>Min. terepmagasság (m)</translation>
    </message>
    <message>
        <source>Highest terrain height (m)</source>
        <translation>Max. terepmagasság (m)</translation>
    </message>
    <message>
        <source>RPC output format</source>
        <translation>RPC kimeneti formátum</translation>
    </message>
    <message>
        <source>Overwrite existing RPC files</source>
        <translation>Meglévő RPC-fájlok felülírása</translation>
    </message>
    <message>
        <source>Raster with RPCs</source>
        <translation>RPC-s raszter</translation>
    </message>
    <message>
        <source>HTML report</source>
        <translation>HTML jelentés</translation>
    </message>
    <message>
        <source>JSON report</source>
        <translation>JSON jelentés</translation>
    </message>
    <message>
        <source>Rigorous RMS at GCPs (m)</source>
        <translation>Szigorú modell RMS az illesztőpontokon (m)</translation>
    </message>
    <message>
        <source>RPC RMS at GCPs (m)</source>
        <translation>RPC RMS az illesztőpontokon (m)</translation>
    </message>
    <message>
        <source>RPC vs rigorous check-grid RMS (px)</source>
        <translation>RPC és szigorú modell, ellenőrző rács RMS (px)</translation>
    </message>
    <message>
        <source>RPC vs rigorous check-grid max (px)</source>
        <translation>RPC és szigorú modell, ellenőrző rács max. (px)</translation>
    </message>
    <message>
        <source>Written RPC via GDAL vs rigorous, max (px)</source>
        <translation>A megírt RPC a GDAL-on át a szigorú modellhez képest, max. (px)</translation>
    </message>
    <message>
        <source>Approximate GSD (m)</source>
        <translation>Becsült terepi pixelméret (m)</translation>
    </message>
    <message>
        <source>Height mode</source>
        <translation>Magassági mód</translation>
    </message>
    <message>
        <source>Say which CRS the GCP coordinates are in (GCP CRS).</source>
        <translation>Adja meg, milyen koordináta-rendszerben vannak az illesztőpontok (GCP CRS).</translation>
    </message>
    <message>
        <source>The height range is empty: the highest terrain height must exceed the lowest.</source>
        <translation>A magassági tartomány üres: a legmagasabb terepmagasságnak nagyobbnak kell lennie a legalacsonyabbnál.</translation>
    </message>
    <message>
        <source>Solving interior and exterior orientation…</source>
        <translation>A belső és a külső tájékozás megoldása…</translation>
    </message>
    <message>
        <source>Fitting the RPC…</source>
        <translation>Az RPC illesztése…</translation>
    </message>
    <message>
        <source>Writing the RPC…</source>
        <translation>Az RPC írása…</translation>
    </message>
    <message>
        <source>Cannot open the DEM </source>
        <translation>A DEM nem nyitható meg: </translation>
    </message>
    <message>
        <source>The GCP CRS is not a CRS GDAL knows: </source>
        <translation>Az illesztőpontok koordináta-rendszerét a GDAL nem ismeri: </translation>
    </message>
    <message>
        <source> (assign its CRS, e.g. with gdal_edit.py -a_srs, or give the GCP heights)</source>
        <translation> (adja meg a koordináta-rendszerét, pl. a gdal_edit.py -a_srs paranccsal, vagy adja meg az illesztőpontok magasságát)</translation>
    </message>
    <message>
        <source>The GCP file has no heights (a .points file): give a DEM to take them from.</source>
        <translation>Az illesztőpontfájlban nincs magasság (.points fájl): adjon meg DEM-et, amelyből venni lehet.</translation>
    </message>
    <message>
        <source>GCP heights taken from the DEM </source>
        <translation>Az illesztőpontok magassága a DEM-ből: </translation>
    </message>
    <message>
        <source>The project has no GCP heights to take the height range from: give a DEM, the minimum and maximum terrain heights, or the project's height range.</source>
        <translation>A projektben nincs illesztőpont-magasság, amelyből a magassági tartomány adódna: adjon meg DEM-et, a legkisebb és legnagyobb terepmagasságot vagy a projekt magassági tartományát.</translation>
    </message>
    <message>
        <source>. QGIS and gdalwarp without -rpc place the scan by it, not by the RPCs beside it (Orthorectify uses the RPCs): write the VRT (the default) or the GeoTIFF instead.</source>
        <translation>. A QGIS és a -rpc nélküli gdalwarp eszerint helyezi el a képet, nem a mellette lévő RPC-k szerint (az Ortorektifikálás az RPC-ket használja): írja inkább a VRT-t (alapértelmezés) vagy a GeoTIFF-et.</translation>
    </message>
    <message>
        <source>The regularization λ must be a finite number ≥ 0.</source>
        <translation>A λ regularizációnak véges, 0-nál nem kisebb számnak kell lennie.</translation>
    </message>
    <message>
        <source>The DEM has no CRS, so the GCP heights cannot be taken from it: </source>
        <translation>A DEM-nek nincs koordináta-rendszere, így az illesztőpontok magassága nem vehető belőle: </translation>
    </message>
    <message>
        <source> cannot be placed on the DEM: check the GCP CRS and coordinates.</source>
        <translation> nem helyezhető el a DEM-en: ellenőrizze az illesztőpontok koordináta-rendszerét és koordinátáit.</translation>
    </message>
    <message>
        <source> lies outside the DEM: give its height or a DEM that covers it.</source>
        <translation> a DEM-en kívül esik: adja meg a magasságát, vagy egy olyan DEM-et, amely lefedi.</translation>
    </message>
    <message>
        <source>The DEM has no data at GCP </source>
        <translation>A DEM-ben nincs adat az illesztőponton: </translation>
    </message>
    <message>
        <source> from </source>
        <translation> innen: </translation>
    </message>
    <message>
        <source>Terrain-independent fit (recommended)</source>
        <translation>Terepfüggetlen illesztés (ajánlott)</translation>
    </message>
    <message>
        <source>Closed form (published, first order)</source>
        <translation>Zárt alak (publikált, elsőfokú)</translation>
    </message>
    <message>
        <source>GCPs only (no camera model)</source>
        <translation>Csak pontokból (kameramodell nélkül)</translation>
    </message>
    <message>
        <source>VRT beside the scan (recommended)</source>
        <translation>VRT a kép mellett (ajánlott)</translation>
    </message>
    <message>
        <source>RPB sidecar</source>
        <translation>RPB kísérőfájl</translation>
    </message>
    <message>
        <source>_RPC.TXT sidecar</source>
        <translation>_RPC.TXT kísérőfájl</translation>
    </message>
    <message>
        <source>GeoTIFF copy with RPC tags</source>
        <translation>GeoTIFF-másolat RPC-címkékkel</translation>
    </message>
    <message>
        <source>The orientation project file does not exist: </source>
        <translation>A tájékozási projektfájl nem létezik: </translation>
    </message>
    <message>
        <source>The DEM does not cover the photo's footprint; using the GCP heights ± 50 m.</source>
        <translation>A DEM nem fedi le a felvétel területét; az illesztőpontok magassága ± 50 m-t használja.</translation>
    </message>
    <message>
        <source>The scan carries its own georeference: </source>
        <translation>A képnek saját georeferálása van: </translation>
    </message>
    <message>
        <source>The output folder does not exist: </source>
        <translation>A kimeneti mappa nem létezik: </translation>
    </message>
    <message>
        <source>Cannot write the report: </source>
        <translation>A jelentés nem írható: </translation>
    </message>
    <message>
        <source>GCP </source>
        <translation>Illesztőpont: </translation>
    </message>
    <message>
        <source>With the regularization λ = {lam} the RPC misses the rigorous model by {mx} px on the check grid (more than {limit} px), so nothing was written: lower λ, or leave REGULARIZATION empty for the automatic choice.</source>
        <translation>λ = {lam} regularizációval az RPC {mx} px-lel tér el a szigorú modelltől az ellenőrző rácson (több mint {limit} px), ezért semmi sem íródott ki: csökkentse a λ-t, vagy hagyja üresen a REGULARIZATION paramétert az automatikus választáshoz.</translation>
    </message>
    <message>
        <source>, but GDAL reads </source>
        <translation>, de a GDAL ezt olvassa: </translation>
    </message>
    <message>
        <source>The project gives the scan's size as </source>
        <translation>A projekt szerint a kép mérete: </translation>
    </message>
</context>
<context>
    <name>GeometryParameters</name>
    <message>
        <source>Object frame</source>
        <translation>Tárgykoordináta-rendszer</translation>
    </message>
    <message>
        <source>Atmospheric refraction</source>
        <translation>Légköri refrakció</translation>
    </message>
    <message>
        <source>The frame the collinearity is solved in. Rigorous (the default of new projects): a local Cartesian frame at the footprint, so Earth curvature and the projection's scale are exact. Projected: the published method, flat in the map projection; the report states its displacement for this photo (m and GSD) and warns above 0.2 GSD.</source>
        <translation>A rendszer, amelyben a kollinearitási egyenleteket megoldja. Szigorú (új projektek alapértelmezése): helyi derékszögű rendszer a felvétel területén, így a Föld görbülete és a vetület méretaránya pontos. Vetületi: a publikált módszer, síkban a térképi vetületben; a jelentés megadja ennek eltolását erre a felvételre (m és terepi pixel), és 0,2 pixel felett figyelmeztet.</translation>
    </message>
    <message>
        <source>Correct the image points for atmospheric refraction (Bertram's K for the standard atmosphere, from the flying and terrain heights). New projects: on. The report gives its size at the image corner in µm and px either way.</source>
        <translation>A képpontok javítása a légköri refrakcióra (Bertram K-ja a normállégkörre, a repülési és a terepmagasságból). Új projektek: bekapcsolva. A jelentés mindkét esetben megadja a nagyságát a kép sarkában µm-ben és px-ben.</translation>
    </message>
    <message>
        <source>As in the project</source>
        <translation>Ahogy a projektben</translation>
    </message>
    <message>
        <source>Rigorous (local ENU through ECEF)</source>
        <translation>Szigorú (helyi ENU az ECEF-en át)</translation>
    </message>
    <message>
        <source>Projected flat frame (published method)</source>
        <translation>Vetületi síkrendszer (publikált módszer)</translation>
    </message>
    <message>
        <source>Correct (standard atmosphere)</source>
        <translation>Javítás (normállégkör)</translation>
    </message>
    <message>
        <source>Do not correct</source>
        <translation>Nincs javítás</translation>
    </message>
</context>
<context>
    <name>ProcessingHelp</name>
    <message>
        <source>yes</source>
        <translation>igen</translation>
    </message>
    <message>
        <source>no</source>
        <translation>nem</translation>
    </message>
    <message>
        <source>optional</source>
        <translation>választható</translation>
    </message>
    <message>
        <source>required</source>
        <translation>kötelező</translation>
    </message>
    <message>
        <source>advanced</source>
        <translation>haladó</translation>
    </message>
    <message>
        <source>Outputs</source>
        <translation>Kimenetek</translation>
    </message>
    <message>
        <source>RPC Ortho</source>
        <translation>RPC Ortho</translation>
    </message>
    <message>
        <source>Parameters</source>
        <translation>Paraméterek</translation>
    </message>
    <message>
        <source>Default</source>
        <translation>Alapértelmezés</translation>
    </message>
</context>
<context>
    <name>Orthorectify</name>
    <message>
        <source>Orthorectify</source>
        <translation>Ortorektifikálás</translation>
    </message>
    <message>
        <source>Orthorectification</source>
        <translation>Ortorektifikálás</translation>
    </message>
    <message>
        <source>Orthorectifies a raster with RPCs over a DEM with GDAL's warper, in-process (the equivalent gdalwarp command line is logged). Unlike the plain command 'gdalwarp -rpc -to RPC_DEM=dem.tif', which silently uses the exact (slow) transformer, the speed choices are explicit: threads, warp memory and how the exact transform is approximated. By default, with nearest-neighbour resampling, the exact RPC + DEM transform is evaluated by the plugin at every output pixel, for a DEM in any CRS (GDAL's exact transform at nodes, GDAL's bilinear DEM at every pixel where a DEM cell line passes); with another resampling, when the DEM is a north-up grid in the target CRS, the exact transform is computed at nodes on the DEM's cell lines (where its bilinear surface has its kinks) and gdalwarp interpolates between them; otherwise GDAL's approximation threshold is chosen. Either way the deviation from the exact transform is measured and kept within 0.05 source pixels. The DEM may be in any CRS; heights are used as they are (consistent datum) or, for ellipsoidal RPCs, made ellipsoidal by the plugin from the DEM's geoid (its compound CRS, or the declared grid or vertical CRS). No occlusion handling: a DSM gives 'ghosts' beside buildings.</source>
        <translation>RPC-s rasztert ortorektifikál DEM-en a GDAL torzítójával, folyamaton belül (az egyenértékű gdalwarp parancssort naplózza). A sima 'gdalwarp -rpc -to RPC_DEM=dem.tif' paranccsal szemben, amely csendben a pontos (lassú) transzformátort használja, a sebességet befolyásoló választások kifejezettek: szálak, torzítási memória és a pontos transzformáció közelítésének módja. Alapértelmezés szerint, legközelebbi szomszéd mintavételezéssel, a pontos RPC + DEM transzformációt a bővítmény minden kimeneti pixelben kiszámítja, bármilyen koordináta-rendszerű DEM-mel (a GDAL pontos transzformációja csomópontokban, a GDAL bilineáris DEM-je minden pixelben, ahol DEM-cellavonal halad át); más mintavételezéssel, ha a DEM északra tájolt rács a cél-koordinátarendszerben, a pontos transzformációt a DEM cellavonalain fekvő csomópontokban számítja (ahol bilineáris felületének törései vannak), és a gdalwarp ezek között interpolál; különben a GDAL közelítési küszöbét választja. Mindkét esetben megméri az eltérést a pontos transzformációtól, és 0,05 forráspixelen belül tartja. A DEM bármely koordináta-rendszerben lehet; a magasságokat úgy használja, ahogy vannak (konzisztens dátum), vagy ellipszoidi RPC-k esetén a bővítmény a DEM geoidjából ellipszoidivá alakítja (összetett koordináta-rendszeréből, a megadott rácsból vagy magassági rendszerből). Takarást nem kezel: egy DSM „szellemeket” ad az épületek mellett.</translation>
    </message>
    <message>
        <source>The RPC VRT written by Generate RPC VRT, or any raster with RPC metadata.</source>
        <translation>Az RPC VRT készítése által írt RPC VRT, vagy bármely RPC-metaadatos raszter.</translation>
    </message>
    <message>
        <source>Terrain heights in metres, any CRS; bilinear interpolation.</source>
        <translation>Terepmagasságok méterben, bármely koordináta-rendszerben; bilineáris interpoláció.</translation>
    </message>
    <message>
        <source>Consistent datum: DEM heights are used as they are (GCP heights and DEM in the same vertical datum). Ellipsoidal: the RPC heights are ellipsoidal; an orthometric DEM is made ellipsoidal by the plugin (h = H + N on the DEM's own grid, N by PROJ).</source>
        <translation>Konzisztens dátum: a DEM magasságait úgy használja, ahogy vannak (az illesztőpontok magassága és a DEM azonos magassági dátumban). Ellipszoidi: az RPC-magasságok ellipszoidiak; a normálmagasságú DEM-et a bővítmény ellipszoidivá alakítja (h = H + N a DEM saját rácsán, N a PROJ-tól).</translation>
    </message>
    <message>
        <source>What the DEM's heights are when the RPC heights are ellipsoidal. Auto: the vertical CRS of a compound DEM CRS, else the project's setting, else the geoid grid the RPC raster records; if none, the heights are used as they are and a warning gives the error this could cause.</source>
        <translation>Mik a DEM magasságai, ha az RPC-magasságok ellipszoidiak. Automatikus: egy összetett DEM-koordinátarendszer magassági rendszere, különben a projekt beállítása, különben az RPC-raszterben rögzített geoidrács; ha egyik sincs, a magasságokat úgy használja, ahogy vannak, és figyelmeztetés adja meg az ebből adódó hibát.</translation>
    </message>
    <message>
        <source>A geoid grid file name or path (egm96_15.gtx, us_nga_egm08_25.tif, a national geoid) or a vertical CRS (EPSG:3855). Empty: EGM96 or the grid the RPC raster records.</source>
        <translation>Geoidrács fájlneve vagy útja (egm96_15.gtx, us_nga_egm08_25.tif, egy nemzeti geoid) vagy magassági rendszer (EPSG:3855). Üresen: az EGM96 vagy az RPC-raszterben rögzített rács.</translation>
    </message>
    <message>
        <source>The report of Generate RPC VRT; its orthophoto row is filled from the project's check points. Empty: the report beside the RPC raster, if any.</source>
        <translation>Az RPC VRT készítése jelentése; ortofotó sorát a projekt ellenőrző pontjaiból tölti ki. Üresen: az RPC-raszter melletti jelentés, ha van.</translation>
    </message>
    <message>
        <source>Leave empty to require a DEM that covers the whole footprint.</source>
        <translation>Hagyja üresen, ha olyan DEM-et kíván meg, amely a teljes területet lefedi.</translation>
    </message>
    <message>
        <source>A projected (or geographic) CRS of the orthophoto.</source>
        <translation>Az ortofotó vetületi (vagy földrajzi) koordináta-rendszere.</translation>
    </message>
    <message>
        <source>Pixel size of the orthophoto; 0 uses the ground sample distance of the RPCs at the centre.</source>
        <translation>Az ortofotó pixelmérete; 0 esetén az RPC-k középponti terepi pixelmérete.</translation>
    </message>
    <message>
        <source>near keeps the scan's grey values (gdalwarp's default); bilinear/cubic are smoother.</source>
        <translation>a near megtartja a kép szürkeértékeit (a gdalwarp alapértelmezése); a bilinear/cubic simább.</translation>
    </message>
    <message>
        <source>Default: the image footprint on the DEM.</source>
        <translation>Alapértelmezés: a kép lefedett területe a DEM-en.</translation>
    </message>
    <message>
        <source>Default 0 (no alpha band).</source>
        <translation>Alapértelmezés 0 (nincs alfasáv).</translation>
    </message>
    <message>
        <source>Adds an alpha band.</source>
        <translation>Alfasávot ad hozzá.</translation>
    </message>
    <message>
        <source>Writes a COG (with overviews).</source>
        <translation>COG-ot ír (áttekintő képekkel).</translation>
    </message>
    <message>
        <source>Internal overviews (average) for fast display.</source>
        <translation>Belső áttekintő képek (átlag) a gyors megjelenítéshez.</translation>
    </message>
    <message>
        <source>−1 (default): with near resampling, the exact transform at every output pixel, for a DEM in any CRS; else the DEM grid (exact transform at nodes on the DEM cell lines, bilinear between them) when the DEM is a north-up grid in the target CRS, else the largest gdalwarp -et of 0.05, 0.035, 0.025, … whose measured deviation from the exact transform is within 0.05 px on the sampled rows. ≥ 0: gdalwarp -et in pixels of the input image (0 = exact, slow).</source>
        <translation>−1 (alapértelmezés): near újramintavételezéssel a pontos transzformáció minden kimeneti pixelben, bármely koordináta-rendszerű DEM-hez; különben a DEM rácsa (pontos transzformáció a DEM cellavonalain fekvő csomópontokban, köztük bilineáris), ha a DEM északra tájolt rács a cél-koordinátarendszerben, különben a 0,05, 0,035, 0,025, … közül a legnagyobb gdalwarp -et, amelynek mért eltérése a pontos transzformációtól a mintavett sorokon 0,05 px-en belül van. ≥ 0: gdalwarp -et a bemeneti kép pixelében (0 = pontos, lassú).</translation>
    </message>
    <message>
        <source>With an explicit approximation error threshold the deviation from the exact transform is measured; above 0.05 px the run fails and nothing is written, unless this is checked.</source>
        <translation>Kifejezetten megadott közelítési küszöb esetén megméri az eltérést a pontos transzformációtól; 0,05 px felett a futás sikertelen és semmi sem íródik ki, hacsak ez nincs bejelölve.</translation>
    </message>
    <message>
        <source>Warp threads (gdalwarp -multi -wo NUM_THREADS).</source>
        <translation>Torzítási szálak (gdalwarp -multi -wo NUM_THREADS).</translation>
    </message>
    <message>
        <source>gdalwarp -wm.</source>
        <translation>gdalwarp -wm.</translation>
    </message>
    <message>
        <source>Tiled, DEFLATE-compressed GeoTIFF; written to a temporary file and renamed when complete.</source>
        <translation>Csempézett, DEFLATE-tömörítésű GeoTIFF; ideiglenes fájlba íródik, és elkészülte után átnevezi.</translation>
    </message>
    <message>
        <source>Checking the inputs and verifying the geometry against the exact transform…</source>
        <translation>A bemenetek ellenőrzése és a geometria összevetése a pontos transzformációval…</translation>
    </message>
    <message>
        <source>Raster with RPCs</source>
        <translation>RPC-s raszter</translation>
    </message>
    <message>
        <source>DEM</source>
        <translation>DEM</translation>
    </message>
    <message>
        <source>Height handling</source>
        <translation>Magasságkezelés</translation>
    </message>
    <message>
        <source>DEM heights (ellipsoidal mode)</source>
        <translation>DEM-magasság (ellipszoidi)</translation>
    </message>
    <message>
        <source>Geoid of the DEM</source>
        <translation>A DEM geoidja</translation>
    </message>
    <message>
        <source>Accuracy report to update (JSON)</source>
        <translation>Frissítendő pontossági jelentés (JSON)</translation>
    </message>
    <message>
        <source>Constant height where the DEM has no data (m)</source>
        <translation>Állandó magasság, ahol a DEM-nek nincs adata (m)</translation>
    </message>
    <message>
        <source>Target CRS</source>
        <translation>Cél koordináta-rendszer</translation>
    </message>
    <message>
        <source>Resolution (target CRS units, 0 = GSD)</source>
        <translation>Felbontás (0 = becsült terepi pixelméret)</translation>
    </message>
    <message>
        <source>Resampling</source>
        <translation>Újramintavételezés</translation>
    </message>
    <message>
        <source>Extent</source>
        <translation>Kiterjedés</translation>
    </message>
    <message>
        <source>Output nodata value</source>
        <translation>Kimeneti nodata érték</translation>
    </message>
    <message>
        <source>Alpha band</source>
        <translation>Alfasáv</translation>
    </message>
    <message>
        <source>Cloud Optimized GeoTIFF</source>
        <translation>Cloud Optimized GeoTIFF</translation>
    </message>
    <message>
        <source>Build overviews</source>
        <translation>Áttekintő képek készítése</translation>
    </message>
    <message>
        <source>Approximation error threshold (source px, −1 = choose and verify)</source>
        <translation>Közelítési küszöb (forráspixel, −1 = választás és ellenőrzés)</translation>
    </message>
    <message>
        <source>Accept a measured deviation above 0.05 px</source>
        <translation>0,05 px feletti mért eltérés elfogadása</translation>
    </message>
    <message>
        <source>Threads (0 = all CPUs)</source>
        <translation>Szálak (0 = minden processzor)</translation>
    </message>
    <message>
        <source>Warp memory (MB)</source>
        <translation>Torzítási memória (MB)</translation>
    </message>
    <message>
        <source>Orthophoto</source>
        <translation>Ortofotó</translation>
    </message>
    <message>
        <source>Equivalent gdalwarp command</source>
        <translation>Egyenértékű gdalwarp parancs</translation>
    </message>
    <message>
        <source>Approximation error threshold (px)</source>
        <translation>Közelítési küszöb (px)</translation>
    </message>
    <message>
        <source>Measured max deviation (px)</source>
        <translation>Mért legnagyobb eltérés (px)</translation>
    </message>
    <message>
        <source>GSD estimate (m)</source>
        <translation>Becsült terepi pixelméret (m)</translation>
    </message>
    <message>
        <source>Orthophoto RMSE at the check points (m)</source>
        <translation>Az ortofotó RMSE-je az ellenőrző pontokon (m)</translation>
    </message>
    <message>
        <source>Check points on the orthophoto</source>
        <translation>Ellenőrző pontok az ortofotón</translation>
    </message>
    <message>
        <source>Updated accuracy report</source>
        <translation>Frissített pontossági jelentés</translation>
    </message>
    <message>
        <source>Updated accuracy report (HTML)</source>
        <translation>Frissített pontossági jelentés (HTML)</translation>
    </message>
    <message>
        <source>No project recorded in the RPC raster: the orthophoto row of the accuracy table is not computed.</source>
        <translation>Az RPC-raszter nem rögzít projektet: a pontossági táblázat ortofotó sora nem számítható.</translation>
    </message>
    <message>
        <source>The project has no check points: the orthophoto row is not computed.</source>
        <translation>A projektnek nincsenek ellenőrző pontjai: az ortofotó sora nem számítható.</translation>
    </message>
    <message>
        <source>Accuracy report updated with the orthophoto row: </source>
        <translation>A pontossági jelentés kiegészült az ortofotó sorával: </translation>
    </message>
    <message>
        <source>The input raster cannot be opened.</source>
        <translation>A bemeneti raszter nem nyitható meg.</translation>
    </message>
    <message>
        <source>The DEM cannot be opened.</source>
        <translation>A DEM nem nyitható meg.</translation>
    </message>
    <message>
        <source>The target CRS is not valid: choose a CRS.</source>
        <translation>A cél-koordinátarendszer érvénytelen: válasszon koordináta-rendszert.</translation>
    </message>
    <message>
        <source>Give the orthophoto's output path (OUTPUT).</source>
        <translation>Adja meg az ortofotó kimeneti útját (OUTPUT).</translation>
    </message>
    <message>
        <source>The project of the RPC raster cannot be read: </source>
        <translation>Az RPC-raszter projektje nem olvasható: </translation>
    </message>
    <message>
        <source>Orthophoto at {n} check points: RMSE_x {x:.3f} m, RMSE_y {y:.3f} m, RMSE_r {r:.3f} m</source>
        <translation>Ortofotó {n} ellenőrző ponton: RMSE_x {x:.3f} m, RMSE_y {y:.3f} m, RMSE_r {r:.3f} m</translation>
    </message>
    <message>
        <source>Cancelled: no orthophoto was written (the output path is untouched).</source>
        <translation>Megszakítva: nem készült ortofotó (a kimeneti út érintetlen).</translation>
    </message>
    <message>
        <source>Output: {w} × {h} px at {res} m; {how}; measured deviation from the exact transform: max {mx:.4f} px, 99.9 % {p:.4f} px, RMS {rms:.4f} px ({n} sample pixels)</source>
        <translation>Kimenet: {w} × {h} px, {res} m; {how}; mért eltérés a pontos transzformációtól: max. {mx:.4f} px, 99,9 % {p:.4f} px, RMS {rms:.4f} px ({n} mintapixel)</translation>
    </message>
    <message>
        <source>With this threshold the geometry deviates from the exact transform by more than 0.05 px (max {mx:.3f} px on the sampled rows): lower ERROR_THRESHOLD or use −1.</source>
        <translation>Ezzel a küszöbbel a geometria több mint 0,05 px-lel tér el a pontos transzformációtól (max. {mx:.3f} px a mintavett sorokon): csökkentse az ERROR_THRESHOLD-ot, vagy használja a −1-et.</translation>
    </message>
    <message>
        <source>Written all the same (ACCEPT_DEVIATION).</source>
        <translation>Ennek ellenére kiírva (ACCEPT_DEVIATION).</translation>
    </message>
    <message>
        <source>Orthophoto written in {s:.1f} s: {p}</source>
        <translation>Ortofotó megírva {s:.1f} s alatt: {p}</translation>
    </message>
    <message>
        <source>Auto (as recorded in the RPC VRT)</source>
        <translation>Auto (ahogy az RPC VRT rögzíti)</translation>
    </message>
    <message>
        <source>Consistent datum</source>
        <translation>Konzisztens dátum</translation>
    </message>
    <message>
        <source>Ellipsoidal with geoid</source>
        <translation>Ellipszoidi, geoiddal</translation>
    </message>
    <message>
        <source>Auto (the DEM's CRS, else the project)</source>
        <translation>Auto (a DEM rendszere, vagy a projekt)</translation>
    </message>
    <message>
        <source>Ellipsoidal</source>
        <translation>Ellipszoidi</translation>
    </message>
    <message>
        <source>Orthometric on the geoid</source>
        <translation>Normálmagasság a geoidon</translation>
    </message>
    <message>
        <source>The orthophoto row cannot be computed: </source>
        <translation>Az ortofotó sora nem számítható: </translation>
    </message>
    <message>
        <source>The accuracy report was not updated: </source>
        <translation>A pontossági jelentés nem frissült: </translation>
    </message>
    <message>
        <source>Nothing was written (check ACCEPT_DEVIATION to write it all the same).</source>
        <translation>Semmi sem íródott ki (jelölje be az ACCEPT_DEVIATION-t, ha mégis ki kell írni).</translation>
    </message>
    <message>
        <source>exact position at every pixel (nodes every {s} px, the DEM at every pixel)</source>
        <translation>pontos hely minden pixelben (csomópontok {s} px-enként, a DEM minden pixelben)</translation>
    </message>
    <message>
        <source>DEM grid of {n} exact nodes every {s:.2f} px</source>
        <translation>A DEM rácsa: {n} pontos csomópont {s:.2f} px-enként</translation>
    </message>
    <message>
        <source>approximation error threshold {et} px</source>
        <translation>közelítési küszöb {et} px</translation>
    </message>
</context>
<context>
    <name>PushbroomRpc</name>
    <message>
        <source>Generate RPC from push-broom metadata</source>
        <translation>RPC készítése tolósöprű metaadatokból</translation>
    </message>
    <message>
        <source>Push-broom satellites</source>
        <translation>Tolósöprű műholdak</translation>
    </message>
    <message>
        <source>Builds the line-of-sight model of a push-broom scene (IRS-1C/1D LISS-III and PAN, SPOT 1–4 …) from its ephemeris, attitude and sensor geometry (JSON, see docs/pushbroom-format.md), fits forward RPCs (ground → image) and reverse RPCs (image → ground), writes the forward RPCs as a VRT beside the raw scene (or an RPB sidecar, also for a raster to be given later) and a validation report: mean, RMSE and max of the line and sample differences between the RPC and the LOS model at independent check points, the reverse RPC's error in metres, and the same check through GDAL's RPC transformer on the written file. The Orthorectify algorithm or gdalwarp -rpc then works on the VRT.</source>
        <translation>Egy tolósöprű (push-broom) felvétel (IRS-1C/1D LISS-III és PAN, SPOT 1–4 …) látóvonal-modelljét építi fel pályaadataiból, helyzetéből és érzékelőgeometriájából (JSON, lásd docs/pushbroom-format.md), előre (terep → kép) és visszafelé (kép → terep) irányú RPC-ket illeszt, az előre irányú RPC-ket VRT-ként a nyers felvétel mellé írja (vagy RPB kísérőfájlként, később megadott raszterhez is), és ellenőrző jelentést ír: az RPC és a látóvonal-modell sor- és oszlopeltéréseinek átlaga, RMSE-je és maximuma független ellenőrző pontokon, a visszafelé irányú RPC hibája méterben, és ugyanez az ellenőrzés a GDAL RPC-transzformátorán át a megírt fájlon. Ezután az Ortorektifikálás algoritmus vagy a gdalwarp -rpc a VRT-n dolgozik.</translation>
    </message>
    <message>
        <source>Scene metadata: image size, timing (UTC epoch), sensor, ephemeris (ECI) and attitude.</source>
        <translation>A felvétel metaadatai: képméret, időzítés (UTC epocha), érzékelő, pályaadatok (ECI) és helyzet.</translation>
    </message>
    <message>
        <source>The raw (level-0/1A) scene, lines in time order. Optional for an RPB: without it, give the RPB's file name (the future raster's base name + .RPB).</source>
        <translation>A nyers (0/1A szintű) felvétel, a sorok időrendben. RPB-hez nem kötelező: nélküle adja meg az RPB fájlnevét (a későbbi raszter alapneve + .RPB).</translation>
    </message>
    <message>
        <source>A VRT needs the raster; an RPB can be written for a raster to be given later.</source>
        <translation>A VRT-hez kell a raszter; RPB később megadott raszterhez is írható.</translation>
    </message>
    <message>
        <source>Default: beside the raster with its base name (.vrt or .RPB). Required without a raster.</source>
        <translation>Alapértelmezés: a raszter mellett, annak alapnevével (.vrt vagy .RPB). Raszter nélkül kötelező.</translation>
    </message>
    <message>
        <source>Lowest ellipsoidal height of the terrain in the scene (m); the fit adds a margin.</source>
        <translation>A terep legalacsonyabb ellipszoidi magassága a felvételen (m); az illesztés ráhagyást ad hozzá.</translation>
    </message>
    <message>
        <source>Highest ellipsoidal height of the terrain in the scene (m).</source>
        <translation>A terep legmagasabb ellipszoidi magassága a felvételen (m).</translation>
    </message>
    <message>
        <source>Polynomial order (3 = full RPC00B); the report shows what each order achieves.</source>
        <translation>Polinom fokszám (3 = teljes RPC00B); a jelentés megmutatja, mit ér el az egyes fokszám.</translation>
    </message>
    <message>
        <source>If off, an existing VRT/RPB of the same name is an error and is left untouched.</source>
        <translation>Kikapcsolva a meglévő azonos nevű VRT/RPB hiba, és érintetlen marad.</translation>
    </message>
    <message>
        <source>Default: beside the RPC file, &lt;name&gt;_pushbroom_report.json.</source>
        <translation>Alapértelmezés: az RPC-fájl mellett, &lt;név&gt;_pushbroom_report.json.</translation>
    </message>
    <message>
        <source>Default: beside the RPC file, &lt;name&gt;_pushbroom_report.html.</source>
        <translation>Alapértelmezés: az RPC-fájl mellett, &lt;név&gt;_pushbroom_report.html.</translation>
    </message>
    <message>
        <source>GDAL finds no RPC in the written file: </source>
        <translation>A GDAL nem talál RPC-t a megírt fájlban: </translation>
    </message>
    <message>
        <source>Push-broom metadata (JSON)</source>
        <translation>Tolósöprű metaadatok (JSON)</translation>
    </message>
    <message>
        <source>Raw scene raster</source>
        <translation>Nyers felvétel (raszter)</translation>
    </message>
    <message>
        <source>RPC output format</source>
        <translation>RPC kimeneti formátum</translation>
    </message>
    <message>
        <source>RPC file</source>
        <translation>RPC-fájl</translation>
    </message>
    <message>
        <source>Lowest terrain height (m)</source>
        <translation>Min. terepmagasság (m)</translation>
    </message>
    <message>
        <source>Highest terrain height (m)</source>
        <translation>Max. terepmagasság (m)</translation>
    </message>
    <message>
        <source>RPC order</source>
        <translation>RPC fokszám</translation>
    </message>
    <message>
        <source>Overwrite an existing RPC file</source>
        <translation>Meglévő RPC-fájl felülírása</translation>
    </message>
    <message>
        <source>Validation report (JSON)</source>
        <translation>Ellenőrző jelentés (JSON)</translation>
    </message>
    <message>
        <source>Validation report (HTML)</source>
        <translation>Ellenőrző jelentés (HTML)</translation>
    </message>
    <message>
        <source>Forward RPC − LOS, line RMSE (px)</source>
        <translation>Előre irányú RPC − látóvonal, sor RMSE (px)</translation>
    </message>
    <message>
        <source>Forward RPC − LOS, sample RMSE (px)</source>
        <translation>Előre irányú RPC − látóvonal, oszlop RMSE (px)</translation>
    </message>
    <message>
        <source>Forward RPC − LOS, line max (px)</source>
        <translation>Előre irányú RPC − látóvonal, sor max. (px)</translation>
    </message>
    <message>
        <source>Forward RPC − LOS, sample max (px)</source>
        <translation>Előre irányú RPC − látóvonal, oszlop max. (px)</translation>
    </message>
    <message>
        <source>Reverse RPC − LOS, horizontal RMSE (m)</source>
        <translation>Visszafelé irányú RPC − látóvonal, vízszintes RMSE (m)</translation>
    </message>
    <message>
        <source>Written RPC via GDAL − LOS, max line/sample (px)</source>
        <translation>A megírt RPC a GDAL-on át − látóvonal, sor/oszlop max. (px)</translation>
    </message>
    <message>
        <source>The highest terrain height must exceed the lowest.</source>
        <translation>A legmagasabb terepmagasságnak nagyobbnak kell lennie a legalacsonyabbnál.</translation>
    </message>
    <message>
        <source>A VRT wraps the raster: give the raw scene raster, or choose the RPB format.</source>
        <translation>A VRT a rasztert foglalja magába: adja meg a nyers felvételt, vagy válassza az RPB formátumot.</translation>
    </message>
    <message>
        <source>The RPC file would replace the raster; choose another name.</source>
        <translation>Az RPC-fájl felülírná a rasztert; válasszon más nevet.</translation>
    </message>
    <message>
        <source>Reading the push-broom metadata…</source>
        <translation>A tolósöprű metaadatok olvasása…</translation>
    </message>
    <message>
        <source>Fitting forward and reverse RPCs to the line-of-sight model…</source>
        <translation>Előre és visszafelé irányú RPC-k illesztése a látóvonal-modellre…</translation>
    </message>
    <message>
        <source>Writing the RPC file…</source>
        <translation>Az RPC-fájl írása…</translation>
    </message>
    <message>
        <source>Checking the written RPC with GDAL's RPC transformer…</source>
        <translation>A megírt RPC ellenőrzése a GDAL RPC-transzformátorával…</translation>
    </message>
    <message>
        <source>Without a raster, give the RPB file name (RPC file).</source>
        <translation>Raszter nélkül adja meg az RPB fájlnevét (RPC-fájl).</translation>
    </message>
    <message>
        <source> — choose another name.</source>
        <translation> — válasszon más nevet.</translation>
    </message>
    <message>
        <source>The output folder does not exist: </source>
        <translation>A kimeneti mappa nem létezik: </translation>
    </message>
    <message>
        <source>VRT beside the raster (recommended)</source>
        <translation>VRT a raszter mellett (ajánlott)</translation>
    </message>
    <message>
        <source>RPB sidecar</source>
        <translation>RPB kísérőfájl</translation>
    </message>
    <message>
        <source>The RPC file exists and overwriting is off: </source>
        <translation>Az RPC-fájl létezik, és a felülírás ki van kapcsolva: </translation>
    </message>
    <message>
        <source>The raster's size does not match the metadata's image size: </source>
        <translation>A raszter mérete nem egyezik a metaadatok képméretével: </translation>
    </message>
    <message>
        <source>Cannot write the report: </source>
        <translation>A jelentés nem írható: </translation>
    </message>
</context>
<context>
    <name>SolveOrientation</name>
    <message>
        <source>Solve orientation (report only)</source>
        <translation>Tájékozás megoldása (csak jelentés)</translation>
    </message>
    <message>
        <source>Frame photos</source>
        <translation>Keretkamerás felvételek</translation>
    </message>
    <message>
        <source>Solves the interior orientation (fiducials) and the exterior orientation (space resection from GCPs) of an orientation project and writes the accuracy report: interior RMS, exterior orientation with standard deviations, residuals per GCP and at check points, image scale and GSD. No RPC is written.</source>
        <translation>Megoldja egy tájékozási projekt belső tájékozását (keretjelek) és külső tájékozását (térbeli hátrametszés illesztőpontokból), és megírja a pontossági jelentést: belső RMS, külső tájékozás szórásokkal, maradék ellentmondások illesztőpontonként és az ellenőrző pontokon, képméretarány és terepi pixelméret. RPC-t nem ír.</translation>
    </message>
    <message>
        <source>Orientation project (.rpcortho.json)</source>
        <translation>Tájékozási projekt (.rpcortho.json)</translation>
    </message>
    <message>
        <source>The orientation project saved by the plugin (camera, fiducials, GCPs, settings).</source>
        <translation>A bővítmény által mentett tájékozási projekt (kamera, keretjelek, illesztőpontok, beállítások).</translation>
    </message>
    <message>
        <source>Include lens distortion</source>
        <translation>Lencseelrajzolás figyelembevétele</translation>
    </message>
    <message>
        <source>Correct the measured image points for the calibrated radial distortion.</source>
        <translation>A mért képpontok javítása a kalibrált radiális elrajzolásra.</translation>
    </message>
    <message>
        <source>HTML report</source>
        <translation>HTML jelentés</translation>
    </message>
    <message>
        <source>Accuracy report for people. Default: beside the project file.</source>
        <translation>Pontossági jelentés embereknek. Alapértelmezés: a projektfájl mellett.</translation>
    </message>
    <message>
        <source>JSON report</source>
        <translation>JSON jelentés</translation>
    </message>
    <message>
        <source>The same numbers for programs (units in the key names). Default: beside the project.</source>
        <translation>Ugyanezek a számok programoknak (mértékegységek a kulcsnevekben). Alapértelmezés: a projekt mellett.</translation>
    </message>
    <message>
        <source>RMS at GCPs (px)</source>
        <translation>RMS az illesztőpontokon (px)</translation>
    </message>
    <message>
        <source>RMS at GCPs (m)</source>
        <translation>RMS az illesztőpontokon (m)</translation>
    </message>
    <message>
        <source>RMS at check points (m)</source>
        <translation>RMS az ellenőrző pontokon (m)</translation>
    </message>
    <message>
        <source>Approximate GSD (m)</source>
        <translation>Becsült terepi pixelméret (m)</translation>
    </message>
    <message>
        <source>Suspected blunders</source>
        <translation>Gyanús durva hibák</translation>
    </message>
    <message>
        <source>The orientation project file does not exist: </source>
        <translation>A tájékozási projektfájl nem létezik: </translation>
    </message>
    <message>
        <source>Cannot write the report: </source>
        <translation>A jelentés nem írható: </translation>
    </message>
</context>
<context>
    <name>OrthoOptions</name>
    <message>
        <source>Empty: &lt;scan&gt;_ortho.tif beside the scan</source>
        <translation>Üresen: &lt;kép&gt;_ortho.tif a kép mellett</translation>
    </message>
    <message>
        <source>GSD of the RPCs</source>
        <translation>az RPC-k terepi pixelmérete</translation>
    </message>
    <message>
        <source>GeoTIFF (*.tif *.tiff)</source>
        <translation>GeoTIFF (*.tif *.tiff)</translation>
    </message>
    <message>
        <source>Orthophoto</source>
        <translation>Ortofotó</translation>
    </message>
    <message>
        <source>Pixel size of the orthophoto (target CRS units); 0: the GSD of the RPCs</source>
        <translation>Az ortofotó pixelmérete (a cél-koordinátarendszer egységeiben); 0: az RPC-k terepi pixelmérete</translation>
    </message>
    <message>
        <source>Resampling</source>
        <translation>Újramintavételezés</translation>
    </message>
    <message>
        <source>Resolution</source>
        <translation>Felbontás</translation>
    </message>
    <message>
        <source>near keeps the scan's grey values (gdalwarp's default); bilinear/cubic are smoother.</source>
        <translation>a near megtartja a kép szürkeértékeit (a gdalwarp alapértelmezése); a bilinear/cubic simább.</translation>
    </message>
</context>
<context>
    <name>ReportView</name>
    <message>
        <source>Open in the web browser</source>
        <translation>Megnyitás a webböngészőben</translation>
    </message>
    <message>
        <source>Open the folder</source>
        <translation>A mappa megnyitása</translation>
    </message>
    <message>
        <source>RPC Ortho report — {file}</source>
        <translation>RPC Ortho jelentés — {file}</translation>
    </message>
</context>
<context>
    <name>ScanCanvas</name>
    <message>
        <source>{v:g} px residual · vectors × {x:.0f}</source>
        <translation>{v:g} px maradék ellentmondás · vektorok × {x:.0f}</translation>
    </message>
</context>
</TS>
