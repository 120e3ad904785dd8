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
        <translation>Helyezés kattintásra</translation>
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
        <translation>RMS {rms_um:.1f} µm = {rms_px:.2f} px · {sigma0} · fölösmérés {red} · szkennelési pixel {pix:.2f} µm</translation>
    </message>
    <message>
        <source>RMS {rms_um:.1f} µm = {rms_px:.2f} px · σ0 {s0:.1f} µm · redundancy {red} · scan pixel {pix:.2f} µm</source>
        <translation type="obsolete">RMS {rms_um:.1f} µm = {rms_px:.2f} px · σ0 {s0:.1f} µm · fölösmérés {red} · szkennelési pixel {pix:.2f} µm</translation>
    </message>
    <message>
        <source>RPC Ortho</source>
        <translation type="obsolete">RPC Ortho</translation>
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
        <translation>A kép {deg}°-kal elforgatva</translation>
    </message>
    <message>
        <source>Scan rotated by {deg}° and mirrored</source>
        <translation>A kép {deg}°-kal elforgatva és tükrözve</translation>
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
        <translation type="obsolete">RPC Ortho</translation>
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
        <translation>Pontok KR</translation>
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
        <translation>σ0 fölösmérés nélkül nem becsülhető (adjon hozzá {needed})</translation>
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
        <source>Angle convention</source>
        <translation>Szögkonvenció</translation>
    </message>
    <message>
        <source>As given, the DEM's datum (consistent)</source>
        <translation>Ahogy megadták, a DTM alapfelülete (konzisztens)</translation>
    </message>
    <message>
        <source>Atmospheric refraction</source>
        <translation>Légköri refrakció</translation>
    </message>
    <message>
        <source>Batch RPC VRTs from known orientations</source>
        <translation>RPC VRT-k kötegben ismert tájékozásokból</translation>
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
        <translation>Megszakítva: az eddig írt VRT-k teljesek; az összesítő jelentés felsorolja a le nem futott sorokat: </translation>
    </message>
    <message>
        <source>Cannot write the summary report: </source>
        <translation>Az összesítő jelentés nem írható: </translation>
    </message>
    <message>
        <source>Consistent: z and the terrain heights are in the DEM's vertical datum (e.g. orthometric), which the RPC heights carry. Ellipsoidal: they are ellipsoidal heights; Orthorectify then gives GDAL ellipsoidal DEM heights.</source>
        <translation>Konzisztens: a z és a terepmagasságok a DTM magassági alapfelületén értendők (pl. ortometrikus), ezt hordozzák az RPC magasságai. Ellipszoidi: ellipszoidi magasságok; az Ortorektifikálás ekkor ellipszoidi DTM-magasságokat ad a GDAL-nak.</translation>
    </message>
    <message>
        <source>Default: &lt;table name&gt;_batch_report.html beside the table.</source>
        <translation>Alapértelmezés: &lt;táblázat neve&gt;_batch_report.html a táblázat mellett.</translation>
    </message>
    <message>
        <source>Default: &lt;table name&gt;_batch_report.json beside the table.</source>
        <translation>Alapértelmezés: &lt;táblázat neve&gt;_batch_report.json a táblázat mellett.</translation>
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
        <translation>Keretkamerás képek</translation>
    </message>
    <message>
        <source>Give the CRS of the photo table.</source>
        <translation>Adja meg a képtáblázat koordináta-rendszerét.</translation>
    </message>
    <message>
        <source>Heights' datum</source>
        <translation>Magassági alapfelület</translation>
    </message>
    <message>
        <source>Highest terrain height (m)</source>
        <translation>Legnagyobb terepmagasság (m)</translation>
    </message>
    <message>
        <source>Include lens distortion</source>
        <translation>Objektívtorzítás figyelembevétele</translation>
    </message>
    <message>
        <source>Lowest terrain height (m)</source>
        <translation>Legkisebb terepmagasság (m)</translation>
    </message>
    <message>
        <source>Model the camera's calibrated radial distortion.</source>
        <translation>A kamera kalibrált radiális elrajzolásának modellezése.</translation>
    </message>
    <message>
        <source>No photo succeeded; the summary report lists why: </source>
        <translation>Egyetlen kép sem sikerült; az összesítő jelentés felsorolja, miért: </translation>
    </message>
    <message>
        <source>One row per photo. Columns: photo (the image file, relative to the CSV's folder or absolute), x, y, z (projection centre, metres), omega, phi, kappa or yaw, pitch, roll (degrees); optional: convention (opk or ypr, for this row), fiducials (a fiducial CSV id,col,row of a film scan).</source>
        <translation>Képenként egy sor. Oszlopok: photo (a képfájl, a CSV mappájához képest vagy abszolút úttal), x, y, z (vetítési centrum, méter), omega, phi, kappa vagy yaw, pitch, roll (fok); nem kötelező: convention (opk vagy ypr, erre a sorra), fiducials (filmszkennelés keretjel-CSV-je: id,col,row).</translation>
    </message>
    <message>
        <source>Overwrite existing VRTs</source>
        <translation>Meglévő VRT-k felülírása</translation>
    </message>
    <message>
        <source>Photo table (CSV)</source>
        <translation>Képtáblázat (CSV)</translation>
    </message>
    <message>
        <source>Photo table: </source>
        <translation>Képtáblázat: </translation>
    </message>
    <message>
        <source>Photos failed</source>
        <translation>Sikertelen képek</translation>
    </message>
    <message>
        <source>Photos written</source>
        <translation>Megírt képek</translation>
    </message>
    <message>
        <source>Pixel size of the digital camera (µm)</source>
        <translation>A digitális kamera pixelmérete (µm)</translation>
    </message>
    <message>
        <source>Polynomial order of the RPC (3 = full RPC00B).</source>
        <translation>Az RPC polinomfoka (3 = teljes RPC00B).</translation>
    </message>
    <message>
        <source>RPC order</source>
        <translation>RPC fokszáma</translation>
    </message>
    <message>
        <source>Replace a VRT of the same name; if off, an existing VRT fails its row. Inputs are never replaced.</source>
        <translation>Az azonos nevű VRT cseréje; kikapcsolva egy meglévő VRT miatt a sora sikertelen. Bemenetet soha nem ír felül.</translation>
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
        <source>The RPCs are fitted over the terrain's height range (in the heights' datum).</source>
        <translation>Az RPC-ket a terep magasságtartományára illeszti (a magassági alapfelületen).</translation>
    </message>
    <message>
        <source>The one camera of all photos: focal_mm, principal_point_mm (from the image centre for a digital camera, ξ right, η up), the distortion table; fiducials_mm for film scans.</source>
        <translation>Az összes kép egyetlen kamerája: focal_mm, principal_point_mm (digitális kameránál a képközépponttól, ξ jobbra, η felfelé), az elrajzolási táblázat; filmszkenneléshez fiducials_mm.</translation>
    </message>
    <message>
        <source>The projected CRS of x, y; omega, phi, kappa are angles in this grid's frame.</source>
        <translation>Az x, y vetületi koordináta-rendszere; az omega, phi, kappa e vetületi rendszer tengelyeihez mért szögek.</translation>
    </message>
    <message>
        <source>The sensor's pixel pitch; leave empty when every row gives a fiducial CSV (film scans).</source>
        <translation>Az érzékelő pixeltávolsága; hagyja üresen, ha minden sor keretjel-CSV-t ad meg (filmszkennelések).</translation>
    </message>
    <message>
        <source>The standard atmosphere's refraction (Bertram) at each photo's flying height.</source>
        <translation>A normállégkör refrakciója (Bertram) minden kép repülési magasságán.</translation>
    </message>
    <message>
        <source>VRTs written</source>
        <translation>Megírt VRT-k</translation>
    </message>
    <message>
        <source>Where the VRTs (&lt;photo name&gt;.vrt) go; empty: beside each photo.</source>
        <translation>Ide kerülnek a VRT-k (&lt;kép neve&gt;.vrt); üresen: minden kép mellé.</translation>
    </message>
    <message>
        <source>Writes an RPC VRT for every photo of a CSV table of known exterior orientations (one row per photo: photo, x, y, z and omega, phi, kappa or yaw, pitch, roll in degrees), all taken with one camera, and one summary report (HTML and JSON) with the status of every row. A row that cannot be done (a missing or non-numeric field, an unknown angle convention, a missing photo, an output that would replace an input) is listed as failed with its reason; the other photos go on. Each RPC is checked through GDAL's RPC transformer against the rigorous camera model.</source>
        <translation>RPC VRT-t ír egy ismert külső tájékozásokat tartalmazó CSV-táblázat minden képéhez (képenként egy sor: photo, x, y, z és omega, phi, kappa vagy yaw, pitch, roll fokban), amelyeket egyetlen kamerával készítettek, valamint egy összesítő jelentést (HTML és JSON) minden sor állapotával. A nem elvégezhető sor (hiányzó vagy nem számszerű mező, ismeretlen szögkonvenció, hiányzó kép, bemenetet felülíró kimenet) sikertelenként szerepel az okával; a többi kép folytatódik. Minden RPC-t a GDAL RPC-transzformátorán át ellenőriz a szigorú kameramodellel szemben.</translation>
    </message>
    <message>
        <source>failed; report: </source>
        <translation>sikertelen; jelentés: </translation>
    </message>
    <message>
        <source>omega, phi, kappa (R = Rω·Rφ·Rκ, camera to ground)</source>
        <translation>omega, phi, kappa (R = Rω·Rφ·Rκ, kamerából terepre)</translation>
    </message>
    <message>
        <source>omega, phi, kappa: the photogrammetric angles in the projected grid. yaw, pitch, roll: aerospace angles of the aircraft (yaw clockwise from true north, pitch nose up, roll right wing down), camera looking down with its image top forward; the meridian convergence is applied. A row's convention column overrides this.</source>
        <translation>omega, phi, kappa: fotogrammetriai szögek a vetületi rendszerben. yaw, pitch, roll: a repülőgép repüléstechnikai szögei (yaw a földrajzi északtól az óramutató irányában, pitch orr fel, roll jobb szárny le), a kamera lefelé néz, képének teteje előre; a meridiánkonvergenciát figyelembe veszi. Egy sor convention oszlopa felülírja.</translation>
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
        <source>yaw, pitch, roll (GNSS/IMU; image top forward)</source>
        <translation>yaw, pitch, roll (GNSS/IMU; a kép teteje előre)</translation>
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
        <translation>: válassza ki a képoszlop és a képsor mezőjét.</translation>
    </message>
    <message>
        <source>A raster with RPCs GDAL reads: VRT, GeoTIFF with the RPC tag, an .RPB or _RPC.TXT beside it.</source>
        <translation>Raszter RPC-vel, amelyet a GDAL olvas: VRT, RPC címkés GeoTIFF, mellette .RPB vagy _RPC.TXT fájllal.</translation>
    </message>
    <message>
        <source>Blunder threshold (standardized residual)</source>
        <translation>Durva hiba küszöbe (standardizált maradék ellentmondás)</translation>
    </message>
    <message>
        <source>CRS of the GCP coordinates when the file does not name one (a CSV crs column wins).</source>
        <translation>Az illesztőpont-koordináták koordináta-rendszere, ha a fájl nem nevez meg egyet (a CSV crs oszlopa elsőbbséget élvez).</translation>
    </message>
    <message>
        <source>CSV id,col,row,x,y[,z,check,crs] (GDAL pixels) or a QGIS Georeferencer .points file.</source>
        <translation>CSV id,col,row,x,y[,z,check,crs] (GDAL képpontok) vagy QGIS Georeferáló .points fájl.</translation>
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
        <translation>Vesszővel elválasztott azonosítók: ezek az illesztőpontok kimaradnak az illesztésből, ellenőrző pontok lesznek.</translation>
    </message>
    <message>
        <source>Correction model</source>
        <translation>Javítási modell</translation>
    </message>
    <message>
        <source>DEM for missing heights</source>
        <translation>DTM a hiányzó magasságokhoz</translation>
    </message>
    <message>
        <source>Default: &lt;name&gt;_refined.vrt beside the image.</source>
        <translation>Alapértelmezés: &lt;név&gt;_refined.vrt a kép mellett.</translation>
    </message>
    <message>
        <source>Default: beside the refined VRT.</source>
        <translation>Alapértelmezés: a pontosított VRT mellett.</translation>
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
        <translation>Ortometrikus magasságokhoz: PROJ geoidrács (egm96_15.gtx) vagy magassági koordináta-rendszer (EPSG:3855).</translation>
    </message>
    <message>
        <source>GCP CRS</source>
        <translation>Illesztőpontok koordináta-rendszere</translation>
    </message>
    <message>
        <source>GCP feature </source>
        <translation>Illesztőpont objektum: </translation>
    </message>
    <message>
        <source>GCP file (.csv or .points)</source>
        <translation>Illesztőpont-fájl (.csv vagy .points)</translation>
    </message>
    <message>
        <source>GCP heights are</source>
        <translation>Az illesztőpontok magasságai</translation>
    </message>
    <message>
        <source>GCP point layer</source>
        <translation>Illesztőpont réteg</translation>
    </message>
    <message>
        <source>GCPs whose standardized residual exceeds it are flagged.</source>
        <translation>Az ennél nagyobb standardizált maradék ellentmondású illesztőpontok meg lesznek jelölve.</translation>
    </message>
    <message>
        <source>GCPs without a height take it from this DEM (bilinear); its heights are of the kind below.</source>
        <translation>A magasság nélküli illesztőpontok ebből a DTM-ből kapják (bilineárisan); magasságai az alább megadott fajtájúak.</translation>
    </message>
    <message>
        <source>Geoid (grid or vertical CRS)</source>
        <translation>Geoid (rácsfájl vagy magassági koordináta-rendszer)</translation>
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
        <translation>Magasság a DTM-ből: </translation>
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
        <translation>Egy-pont-kihagyásos RMS (m)</translation>
    </message>
    <message>
        <source>Leave-one-out RMS (px)</source>
        <translation>Egy-pont-kihagyásos RMS (px)</translation>
    </message>
    <message>
        <source>Measures and removes the bias of an existing RPC (vendor RPCs of QuickBird, WorldView, Pleiades, SPOT, or any RPC raster) with GCPs: an image-space correction (shift, shift and drift along the rows, or affine) fitted by least squares, with σ0, parameter standard deviations, residuals before and after in pixels and metres, blunder flags, check points and leave-one-out residuals. The refined RPC is written as a plain RPC00B in a VRT beside the image (checked through GDAL's RPC transformer), which Orthorectify reads as it is.</source>
        <translation>Egy meglévő RPC (QuickBird, WorldView, Pléiades, SPOT szállítói RPC-je vagy bármely RPC-s raszter) szabályos hibáját méri és távolítja el illesztőpontokkal: képtérbeli javítás (eltolás, eltolás és a sorok mentén sodródás, vagy affin) legkisebb négyzetes illesztéssel, σ0-lal, a paraméterek középhibáival, a maradék ellentmondásokkal előtte és utána képpontban és méterben, durva hiba jelzéssel, ellenőrző pontokkal és egy-pont-kihagyásos maradékokkal. A pontosított RPC egyszerű RPC00B-ként egy VRT-be kerül a kép mellé (a GDAL RPC transzformátorával ellenőrizve), amelyet az Ortorektifikálás változatlanul olvas.</translation>
    </message>
    <message>
        <source>No GCPs: give a GCP file (.csv or .points) or a GCP point layer.</source>
        <translation>Nincsenek illesztőpontok: adjon meg illesztőpont-fájlt (.csv vagy .points) vagy illesztőpont réteget.</translation>
    </message>
    <message>
        <source>Orientation project the VRT belongs to</source>
        <translation>A tájékozási projekt, amelyhez a VRT tartozik</translation>
    </message>
    <message>
        <source>Overwrite an existing refined VRT</source>
        <translation>Meglévő pontosított VRT felülírása</translation>
    </message>
    <message>
        <source>Pixel column field</source>
        <translation>Képoszlop mező</translation>
    </message>
    <message>
        <source>Pixel row field</source>
        <translation>Képsor mező</translation>
    </message>
    <message>
        <source>Points at the GCPs' ground positions, with their pixel column and row in fields.</source>
        <translation>Pontok az illesztőpontok terepi helyén, képoszlopukkal és képsorukkal mezőkben.</translation>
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
        <translation>Az RPC magasságai ellipszoidiak: az ortometrikus magasságok az alábbi geoiddal lesznek átszámítva.</translation>
    </message>
    <message>
        <source>RPC raster</source>
        <translation>RPC-s raszter</translation>
    </message>
    <message>
        <source>Recorded in the refined VRT, so that the Ground control dock may replace its own output.</source>
        <translation>A pontosított VRT-be kerül, hogy az Illesztőpontok panel lecserélhesse a saját kimenetét.</translation>
    </message>
    <message>
        <source>Refine RPC with GCPs</source>
        <translation>RPC pontosítása illesztőpontokkal</translation>
    </message>
    <message>
        <source>Refined RPC raster (VRT)</source>
        <translation>Pontosított RPC-s raszter (VRT)</translation>
    </message>
    <message>
        <source>Replace &lt;name&gt;_refined.vrt if it exists (never the input).</source>
        <translation>A &lt;név&gt;_refined.vrt cseréje, ha létezik (a bemenetet soha).</translation>
    </message>
    <message>
        <source>Satellite images</source>
        <translation>Űrfelvételek</translation>
    </message>
    <message>
        <source>Shift: 2 parameters; shift and drift: a shift drifting along the rows (time); affine: 6.</source>
        <translation>Eltolás: 2 paraméter; eltolás és sodródás: a sorok (az idő) mentén változó eltolás; affin: 6.</translation>
    </message>
    <message>
        <source>Suspected blunders</source>
        <translation>Durva hibára gyanús pontok</translation>
    </message>
    <message>
        <source>The GCP layer has no field </source>
        <translation>Az illesztőpont rétegnek nincs ilyen mezője: </translation>
    </message>
    <message>
        <source>The GCPs' CRS is not known: give the GCP CRS.</source>
        <translation>Az illesztőpontok koordináta-rendszere ismeretlen: adja meg.</translation>
    </message>
    <message>
        <source>The RPC raster cannot be opened.</source>
        <translation>Az RPC-s raszter nem nyitható meg.</translation>
    </message>
    <message>
        <source>True for check points (not fitted).</source>
        <translation>Igaz az ellenőrző pontoknál (nem illesztett).</translation>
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
        <translation>ortometrikus (a geoid felett)</translation>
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
        <translation>{model}: σ0 {s0} px; illesztőpontok RMS {before} → {after} px; ellenőrző pontok RMS {check} px; egy-pont-kihagyásos {loo} px ({loo_m} m); a pontosított RPC a GDAL-on át {gdal} px-re van a pontosított modelltől</translation>
    </message>
    <message>
        <source>σ0 (px)</source>
        <translation>σ0 (px)</translation>
    </message>
</context>
</TS>
